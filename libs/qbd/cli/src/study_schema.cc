#include "study_schema.h"

#include <cmath>
#include <map>

#include "absl/strings/str_format.h"

#include "json.h"

namespace blendsim::qbd::cli {
namespace {

using K = FieldKind;

const std::map<std::string, std::vector<StudyField>>& Tables() {
  static const auto* tables = new std::map<std::string, std::vector<StudyField>>{
      {"study",
       {{.name = "data",
         .kind = K::kString,
         .description = "data CSV, relative to the study file",
         .required = true,
         .min_length = 1},
        {.name = "factors",
         .kind = K::kObjectList,
         .description = "process factors in model order (x1, x2, ...); with components: z1, z2, "
                        "...; column names unique",
         .object = "factor"},
        {.name = "components",
         .kind = K::kObjectList,
         .description = "mixture components (fractions summing to 1): a Scheffé fit (qbd fit only)",
         .object = "component",
         .min_items = 2},
        {.name = "total",
         .kind = K::kNumber,
         .description = "with components: the mixture total in original units (e.g. 100 for "
                        "percent, a batch's grams); the equation is also printed in amounts "
                        "total x fraction (> 0)",
         .minimum = 0,
         .exclusive_minimum = true},
        {.name = "blocks",
         .kind = K::kObject,
         .description = "the block column: a fit with a block effect (qbd fit only)",
         .object = "blocks"},
        {.name = "responses",
         .kind = K::kObjectList,
         .description = "responses to fit",
         .object = "response",
         .min_items = 1}}},
      {"factor",
       {{.name = "column",
         .kind = K::kString,
         .description = "data column",
         .required = true,
         .min_length = 1},
        {.name = "name",
         .kind = K::kString,
         .description = "the same as column (older files)",
         .min_length = 1},
        {.name = "label",
         .kind = K::kString,
         .description = "figure axis label with unit, e.g. \"fill level [%]\""},
        {.name = "type",
         .kind = K::kString,
         .description = "numeric (default: coded -1 at low, +1 at high) or categorical (levels, "
                        "effect coded)",
         .choices = {"numeric", "categorical"}},
        {.name = "levels",
         .kind = K::kStringList,
         .description = "a categorical factor's level names as the data column writes them, in "
                        "code order (the last is coded -1, ..., -1)",
         .min_length = 1,
         .min_items = 2,
         .max_items = 10,
         .unique_items = true},
        {.name = "low",
         .kind = K::kNumber,
         .description = "actual value coded -1 (a numeric factor; finite)"},
        {.name = "high",
         .kind = K::kNumber,
         .description = "actual value coded +1 (a numeric factor; > low)"},
        {.name = "fixed",
         .kind = K::kNumberOrString,
         .description = "hold at this value in optimize, space, par (inside [low, high]); a "
                        "categorical factor: one of its levels"},
        {.name = "range",
         .kind = K::kNumberPair,
         .description = "search only [LOW, HIGH] inside [low, high], LOW < HIGH (a numeric "
                        "factor)"}}},
      {"component",
       {{.name = "column",
         .kind = K::kString,
         .description = "data column of the component's fraction",
         .required = true,
         .min_length = 1},
        {.name = "lower",
         .kind = K::kNumber,
         .description = "lower bound, fraction in [0, 1) (default 0)",
         .minimum = 0,
         .maximum = 1,
         .exclusive_maximum = true},
        {.name = "upper",
         .kind = K::kNumber,
         .description = "upper bound, fraction in (lower, 1] (default 1)",
         .minimum = 0,
         .maximum = 1,
         .exclusive_minimum = true}}},
      {"blocks",
       {{.name = "column",
         .kind = K::kString,
         .description = "data column naming each run's block",
         .required = true,
         .min_length = 1}}},
      {"response",
       {{.name = "column",
         .kind = K::kString,
         .description = "data column",
         .required = true,
         .min_length = 1},
        {.name = "label", .kind = K::kString, .description = "figure label with unit"},
        {.name = "model",
         .kind = K::kString,
         .description = "linear | 2fi | quadratic | term list (x1,x2,x1x2); mixtures: linear | "
                        "quadratic | special-cubic | Scheffé terms (x1,x2,x1x2,x1z1)",
         .min_length = 1},
        {.name = "specification",
         .kind = K::kObject,
         .description = "acceptance limits (space, par)",
         .object = "specification"},
        {.name = "desirability",
         .kind = K::kObject,
         .description = "desirability bounds (optimize, desirability)",
         .object = "desirability"},
        {.name = "goal",
         .kind = K::kString,
         .description = "deprecated: inside desirability",
         .deprecated = true,
         .choices = {"maximize", "max", "minimize", "min", "target", "range", "in_range"}},
        {.name = "lower",
         .kind = K::kNumber,
         .description = "deprecated: desirability and specification lower",
         .deprecated = true},
        {.name = "upper",
         .kind = K::kNumber,
         .description = "deprecated: desirability and specification upper (> lower)",
         .deprecated = true},
        {.name = "target",
         .kind = K::kNumber,
         .description = "deprecated: inside desirability",
         .deprecated = true},
        {.name = "weight",
         .kind = K::kNumber,
         .description = "deprecated: inside desirability",
         .deprecated = true,
         .minimum = 0.1,
         .maximum = 10},
        {.name = "importance",
         .kind = K::kNumber,
         .description = "deprecated: inside desirability",
         .deprecated = true,
         .minimum = 1,
         .maximum = 5}}},
      {"specification",
       {{.name = "lower", .kind = K::kNumber, .description = "lower specification limit"},
        {.name = "upper",
         .kind = K::kNumber,
         .description = "upper specification limit (> lower where both are given)"}}},
      {"desirability",
       {{.name = "goal",
         .kind = K::kString,
         .description = "maximize | minimize | target | range (max, min, in_range also)",
         .choices = {"maximize", "max", "minimize", "min", "target", "range", "in_range"}},
        {.name = "lower", .kind = K::kNumber, .description = "lower desirability bound"},
        {.name = "upper",
         .kind = K::kNumber,
         .description = "upper desirability bound (> lower where both are given)"},
        {.name = "target",
         .kind = K::kNumber,
         .description = "target (goal target), in [lower, upper]"},
        {.name = "weight",
         .kind = K::kNumber,
         .description = "shape exponent (default 1)",
         .minimum = 0.1,
         .maximum = 10},
        {.name = "importance",
         .kind = K::kNumber,
         .description = "relative importance (default 3)",
         .minimum = 1,
         .maximum = 5}}},
  };
  return *tables;
}

const std::map<std::string, std::vector<StudyRule>>& Rules() {
  static const auto* rules = new std::map<std::string, std::vector<StudyRule>>{
      {"factor",
       {{.field = "type",
         .value = "categorical",
         .then_required = {"levels"},
         .then_forbidden = {"low", "high", "range"},
         .else_required = {"low", "high"},
         .else_forbidden = {"levels"}}}},
  };
  return *rules;
}

void WriteRange(Json& j, const StudyField& f) {
  if (std::isfinite(f.minimum))
    j.Key(f.exclusive_minimum ? "exclusiveMinimum" : "minimum").Number(f.minimum);
  if (std::isfinite(f.maximum))
    j.Key(f.exclusive_maximum ? "exclusiveMaximum" : "maximum").Number(f.maximum);
}

// {"required": [...]} or {"not": {"anyOf": [{"required": [one]}, ...]}} pieces of a rule.
void WriteRequiredForbidden(Json& j, const std::vector<std::string>& required,
                            const std::vector<std::string>& forbidden) {
  j.BeginObject();
  if (!required.empty()) j.Key("required").Strings(required);
  if (!forbidden.empty()) {
    j.Key("not").BeginObject().Key("anyOf").BeginArray();
    for (const std::string& f : forbidden) j.BeginObject().Key("required").Strings({f}).EndObject();
    j.EndArray().EndObject();
  }
  j.EndObject();
}

void WriteObject(Json& j, const std::string& object) {
  const std::vector<StudyField>& fields = StudyFields(object);
  j.Key("type").String("object").Key("additionalProperties").Bool(false);
  std::vector<std::string> required;
  j.Key("properties").BeginObject();
  for (const StudyField& f : fields) {
    if (f.required) required.push_back(f.name);
    j.Key(f.name).BeginObject().Key("description").String(f.description);
    if (f.deprecated) j.Key("deprecated").Bool(true);
    switch (f.kind) {
      case K::kString:
        j.Key("type").String("string");
        if (!f.choices.empty()) j.Key("enum").Strings(f.choices);
        if (f.min_length > 0) j.Key("minLength").Int(f.min_length);
        break;
      case K::kNumber:
        j.Key("type").String("number");
        WriteRange(j, f);
        break;
      case K::kNumberOrString:
        j.Key("type").Strings({"number", "string"});
        WriteRange(j, f);
        break;
      case K::kNumberPair:
        j.Key("type").String("array").Key("items").BeginObject().Key("type").String("number");
        WriteRange(j, f);
        j.EndObject().Key("minItems").Int(2).Key("maxItems").Int(2);
        break;
      case K::kStringList:
        j.Key("type").String("array").Key("items").BeginObject().Key("type").String("string");
        if (f.min_length > 0) j.Key("minLength").Int(f.min_length);
        j.EndObject();
        break;
      case K::kObject:
        WriteObject(j, f.object);
        break;
      case K::kObjectList:
        j.Key("type").String("array").Key("items").BeginObject();
        WriteObject(j, f.object);
        j.EndObject();
        break;
    }
    if (f.kind == K::kObjectList || f.kind == K::kStringList) {
      if (f.min_items > 0) j.Key("minItems").Int(f.min_items);
      if (f.max_items > 0) j.Key("maxItems").Int(f.max_items);
      if (f.unique_items) j.Key("uniqueItems").Bool(true);
    }
    j.EndObject();
  }
  j.EndObject();
  if (!required.empty()) j.Key("required").Strings(required);
  const std::vector<StudyRule>& rules = StudyRules(object);
  if (rules.empty()) return;
  j.Key("allOf").BeginArray();
  for (const StudyRule& r : rules) {
    j.BeginObject().Key("if").BeginObject().Key("properties").BeginObject();
    j.Key(r.field).BeginObject().Key("const").String(r.value).EndObject().EndObject();
    j.Key("required").Strings({r.field}).EndObject();
    j.Key("then");
    WriteRequiredForbidden(j, r.then_required, r.then_forbidden);
    j.Key("else");
    WriteRequiredForbidden(j, r.else_required, r.else_forbidden);
    j.EndObject();
  }
  j.EndArray();
}

}  // namespace

const std::vector<StudyField>& StudyFields(const std::string& object) {
  static const std::vector<StudyField> kNone;
  const auto it = Tables().find(object);
  return it == Tables().end() ? kNone : it->second;
}

const StudyField* FindStudyField(const std::string& object, const std::string& name) {
  for (const StudyField& f : StudyFields(object)) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

const std::vector<StudyRule>& StudyRules(const std::string& object) {
  static const std::vector<StudyRule> kNone;
  const auto it = Rules().find(object);
  return it == Rules().end() ? kNone : it->second;
}

std::string RangeText(const StudyField& f) {
  const bool lo = std::isfinite(f.minimum), hi = std::isfinite(f.maximum);
  if (lo && hi) {
    return absl::StrFormat("in %s%g, %g%s", f.exclusive_minimum ? "(" : "[", f.minimum, f.maximum,
                           f.exclusive_maximum ? ")" : "]");
  }
  if (lo) return absl::StrFormat("%s %g", f.exclusive_minimum ? ">" : ">=", f.minimum);
  if (hi) return absl::StrFormat("%s %g", f.exclusive_maximum ? "<" : "<=", f.maximum);
  return "";
}

bool InRange(const StudyField& f, double v) {
  if (!std::isfinite(v)) return false;
  if (f.exclusive_minimum ? !(v > f.minimum) : !(v >= f.minimum)) return false;
  if (f.exclusive_maximum ? !(v < f.maximum) : !(v <= f.maximum)) return false;
  return true;
}

std::vector<std::string> StudyFieldNames(const std::string& object) {
  std::vector<std::string> names;
  for (const StudyField& f : StudyFields(object)) names.push_back(f.name);
  return names;
}

std::string StudySchemaJson() {
  Json j;
  j.BeginObject()
      .Key("$schema")
      .String("https://json-schema.org/draft/2020-12/schema")
      .Key("title")
      .String("blendsim qbd study file (YAML)");
  WriteObject(j, "study");
  j.EndObject();
  return j.str();
}

}  // namespace blendsim::qbd::cli
