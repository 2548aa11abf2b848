#include "study_schema.h"

#include <map>

#include "json.h"

namespace blendsim::qbd::cli {
namespace {

using K = FieldKind;

const std::map<std::string, std::vector<StudyField>>& Tables() {
  static const auto* tables = new std::map<std::string, std::vector<StudyField>>{
      {"study",
       {{"data", K::kString, "data CSV, relative to the study file", "", true},
        {"factors", K::kObjectList,
         "process factors in model order (x1, x2, ...); with components: z1, z2, ...", "factor"},
        {"components", K::kObjectList,
         "mixture components (fractions summing to 1): a Scheffé fit (qbd fit only)", "component"},
        {"blocks", K::kObject, "the block column: a fit with a block effect (qbd fit only)",
         "blocks"},
        {"responses", K::kObjectList, "responses to fit", "response"}}},
      {"factor",
       {{"column", K::kString, "data column", "", true},
        {"name", K::kString, "the same as column (older files)"},
        {"label", K::kString, "figure axis label with unit, e.g. \"fill level [%]\""},
        {"low", K::kNumber, "actual value coded -1", "", true},
        {"high", K::kNumber, "actual value coded +1 (> low)", "", true},
        {"fixed", K::kNumber, "hold at this value in optimize, space, par (inside [low, high])"},
        {"range", K::kNumberPair, "search only [LOW, HIGH] inside [low, high]"}}},
      {"component",
       {{"column", K::kString, "data column of the component's fraction", "", true},
        {"lower", K::kNumber, "lower bound, fraction in [0, 1) (default 0)"},
        {"upper", K::kNumber, "upper bound, fraction in (lower, 1] (default 1)"}}},
      {"blocks", {{"column", K::kString, "data column naming each run's block", "", true}}},
      {"response",
       {{"column", K::kString, "data column", "", true},
        {"label", K::kString, "figure label with unit"},
        {"model", K::kString,
         "linear | 2fi | quadratic | term list (x1,x2,x1x2); mixtures: linear | quadratic | "
         "special-cubic | Scheffé terms (x1,x2,x1x2,x1z1)"},
        {"specification", K::kObject, "acceptance limits (space, par)", "specification"},
        {"desirability", K::kObject, "desirability bounds (optimize, desirability)",
         "desirability"},
        {"goal", K::kString, "deprecated: inside desirability", "", false, true},
        {"lower", K::kNumber, "deprecated: desirability and specification lower", "", false, true},
        {"upper", K::kNumber, "deprecated: desirability and specification upper", "", false, true},
        {"target", K::kNumber, "deprecated: inside desirability", "", false, true},
        {"weight", K::kNumber, "deprecated: inside desirability", "", false, true},
        {"importance", K::kNumber, "deprecated: inside desirability", "", false, true}}},
      {"specification",
       {{"lower", K::kNumber, "lower specification limit"},
        {"upper", K::kNumber, "upper specification limit"}}},
      {"desirability",
       {{"goal", K::kString, "maximize | minimize | target | range"},
        {"lower", K::kNumber, "lower desirability bound"},
        {"upper", K::kNumber, "upper desirability bound"},
        {"target", K::kNumber, "target (goal target)"},
        {"weight", K::kNumber, "shape exponent, > 0 (default 1)"},
        {"importance", K::kNumber, "1..5 (default 3)"}}},
  };
  return *tables;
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
        break;
      case K::kNumber:
        j.Key("type").String("number");
        break;
      case K::kNumberPair:
        j.Key("type").String("array").Key("items").BeginObject().Key("type").String("number");
        j.EndObject().Key("minItems").Int(2).Key("maxItems").Int(2);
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
    j.EndObject();
  }
  j.EndObject();
  if (!required.empty()) j.Key("required").Strings(required);
}

}  // namespace

const std::vector<StudyField>& StudyFields(const std::string& object) {
  static const std::vector<StudyField> kNone;
  const auto it = Tables().find(object);
  return it == Tables().end() ? kNone : it->second;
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
