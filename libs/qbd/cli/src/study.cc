#include "study.h"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <iostream>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "blendsim/common/status_macros.h"
#include "study_schema.h"

namespace blendsim::qbd::cli {

absl::StatusOr<Factor> ParseFactorFlag(const std::string& text, std::vector<std::string>* levels) {
  if (const size_t eq = text.find('='); eq != std::string::npos && levels != nullptr) {
    const std::string column = text.substr(0, eq);
    *levels = absl::StrSplit(text.substr(eq + 1), ',');
    if (column.empty() || levels->size() < kMinCategoricalLevels ||
        levels->size() > kMaxCategoricalLevels) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--factor '", text, "': a categorical factor is COLUMN=LEVEL1,LEVEL2,... with ",
          kMinCategoricalLevels, " to ", kMaxCategoricalLevels, " levels, e.g. material=A,B,C"));
    }
    return Factor{column, -1, 1};
  }
  const std::vector<std::string> parts = absl::StrSplit(text, ':');
  if (parts.size() != 3 || parts[0].empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--factor '", text,
        "': expected COLUMN:LOW:HIGH, e.g. speed_rpm:15:25, or COLUMN=LEVEL1,LEVEL2,... "
        "for a categorical factor"));
  }
  BLENDSIM_ASSIGN_OR_RETURN(double low, ParseNumber(parts[1], "--factor " + parts[0] + " low"));
  BLENDSIM_ASSIGN_OR_RETURN(double high, ParseNumber(parts[2], "--factor " + parts[0] + " high"));
  return Factor{parts[0], low, high};
}

absl::StatusOr<MixtureComponent> ParseComponentFlag(const std::string& text) {
  const std::vector<std::string> parts = absl::StrSplit(text, ':');
  if ((parts.size() != 1 && parts.size() != 3) || parts[0].empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--component '", text, "': expected NAME or NAME:LOW:HIGH (fractions), e.g. api:0.05:0.2"));
  }
  MixtureComponent c{parts[0], 0, 1};
  if (parts.size() == 3) {
    BLENDSIM_ASSIGN_OR_RETURN(c.lower, ParseNumber(parts[1], "--component " + c.name + " low"));
    BLENDSIM_ASSIGN_OR_RETURN(c.upper, ParseNumber(parts[2], "--component " + c.name + " high"));
  }
  return c;
}

namespace {

absl::StatusOr<double> OptionalNumber(const std::string& text, const std::string& what,
                                      double empty_value) {
  if (text.empty()) return empty_value;
  return ParseNumber(text, what);
}

// COLUMN:MODEL:GOAL:LOWER:UPPER[:TARGET[:WEIGHT[:IMPORTANCE]]] (desirability bounds) or
// COLUMN:MODEL:LOWER:UPPER (specification limits; either may be empty).
absl::StatusOr<ResponseSpec> ParseResponseFlag(const std::string& text, ResponseFlagKind kind) {
  const bool with_goal = kind == ResponseFlagKind::kDesirability;
  const std::vector<std::string> p = absl::StrSplit(text, ':');
  const size_t min_parts = with_goal ? 5 : 4;
  const size_t max_parts = with_goal ? 8 : 4;
  if (p.size() < min_parts || p.size() > max_parts || p[0].empty() || p[1].empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--response '", text, "': expected ",
        with_goal ? "COLUMN:MODEL:GOAL:LOWER:UPPER[:TARGET[:WEIGHT[:IMPORTANCE]]], e.g. "
                    "cu_pct:x1,x2,x3,x1x3,x2x3:min:0:5"
                  : "COLUMN:MODEL:LOWER:UPPER (a limit may be empty), e.g. cu_pct:quadratic::5"));
  }
  ResponseSpec r;
  r.column = p[0];
  r.model = p[1];
  size_t i = 2;
  const std::string what = "--response " + r.column;
  if (!with_goal) {
    BLENDSIM_ASSIGN_OR_RETURN(r.spec_lower, OptionalNumber(p[2], what + " lower", -kInf));
    BLENDSIM_ASSIGN_OR_RETURN(r.spec_upper, OptionalNumber(p[3], what + " upper", kInf));
    return r;
  }
  BLENDSIM_ASSIGN_OR_RETURN(Goal g, ParseGoal(p[i++]));
  r.goal = g;
  r.has_desirability = true;
  BLENDSIM_ASSIGN_OR_RETURN(r.desirability_lower, OptionalNumber(p[i++], what + " lower", -kInf));
  BLENDSIM_ASSIGN_OR_RETURN(r.desirability_upper, OptionalNumber(p[i++], what + " upper", kInf));
  if (i < p.size()) {
    BLENDSIM_ASSIGN_OR_RETURN(r.target, OptionalNumber(p[i++], what + " target", std::nan("")));
  }
  if (i < p.size()) {
    BLENDSIM_ASSIGN_OR_RETURN(r.weight, OptionalNumber(p[i++], what + " weight", 1));
  }
  if (i < p.size()) {
    BLENDSIM_ASSIGN_OR_RETURN(r.importance, OptionalNumber(p[i++], what + " importance", 3));
  }
  return r;
}

// A number field where present (its range was checked by ValidateFields).
absl::Status ReadNumber(const YAML::Node& node, const char* key, const std::string& path,
                        double* out) {
  if (!node[key]) return absl::OkStatus();
  BLENDSIM_ASSIGN_OR_RETURN(*out, YamlAs<double>(node[key], absl::StrCat(path, ".", key)));
  return absl::OkStatus();
}

std::string Quoted(const std::vector<std::string>& values) { return absl::StrJoin(values, ", "); }

// Levenshtein distance (insertions, deletions, substitutions each 1).
int EditDistance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// Refuses keys the schema does not have, naming them with their path and suggesting the
// nearest field (edit distance at most 2, or at most a third of the key's length if longer).
absl::Status CheckKeys(const YAML::Node& node, const std::string& path,
                       const std::vector<std::string>& allowed) {
  if (!node.IsMap()) return absl::InvalidArgumentError(path + " must be a map");
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string nearest;
    int best = std::max(2, static_cast<int>(key.size()) / 3) + 1;
    for (const std::string& field : allowed) {
      const int d = EditDistance(absl::AsciiStrToLower(key), field);
      if (d < best) {
        best = d;
        nearest = field;
      }
    }
    return absl::InvalidArgumentError(
        absl::StrCat(path, ".", key, " is not a field",
                     nearest.empty() ? "" : absl::StrCat("; did you mean ", nearest, "?"),
                     " (fields: ", absl::StrJoin(allowed, ", "), ")"));
  }
  return absl::OkStatus();
}

std::string FieldPath(const std::string& path, const std::string& key) {
  return path.empty() ? key : absl::StrCat(path, ".", key);
}

absl::Status OutOfRange(const std::string& path, const StudyField& f, const std::string& got) {
  return absl::InvalidArgumentError(absl::StrCat(
      path, " must be ", RangeText(f).empty() ? "a finite number" : RangeText(f), ", got ", got));
}

absl::Status CheckNumber(const YAML::Node& v, const StudyField& f, const std::string& path) {
  BLENDSIM_ASSIGN_OR_RETURN(double x, YamlAs<double>(v, path));
  if (!InRange(f, x)) return OutOfRange(path, f, absl::StrFormat("%g", x));
  return absl::OkStatus();
}

absl::Status ValidateFields(const YAML::Node& node, const std::string& object,
                            const std::string& path);

// One field's value against its row: type, choices, length, range, item counts, uniqueness.
absl::Status ValidateValue(const YAML::Node& v, const StudyField& f, const std::string& p) {
  switch (f.kind) {
    case FieldKind::kString: {
      if (!v.IsScalar()) return absl::InvalidArgumentError(p + " must be a string");
      BLENDSIM_ASSIGN_OR_RETURN(std::string text, YamlAs<std::string>(v, p));
      if (!f.choices.empty() &&
          std::find(f.choices.begin(), f.choices.end(), text) == f.choices.end()) {
        return absl::InvalidArgumentError(
            absl::StrCat(p, " must be one of ", Quoted(f.choices), ", got '", text, "'"));
      }
      if (static_cast<int>(text.size()) < f.min_length) {
        return absl::InvalidArgumentError(p + " must not be empty");
      }
      return absl::OkStatus();
    }
    case FieldKind::kNumber:
      return CheckNumber(v, f, p);
    case FieldKind::kNumberOrString: {
      if (!v.IsScalar()) return absl::InvalidArgumentError(p + " must be a number or a level name");
      double x = 0;
      if (absl::SimpleAtod(v.as<std::string>(), &x) && !InRange(f, x)) {
        return OutOfRange(p, f, absl::StrFormat("%g", x));
      }
      return absl::OkStatus();
    }
    case FieldKind::kNumberPair: {
      if (!v.IsSequence() || v.size() != 2) {
        return absl::InvalidArgumentError(p + " must be a list of two numbers [LOW, HIGH]");
      }
      for (size_t i = 0; i < 2; ++i) {
        BLENDSIM_RETURN_IF_ERROR(CheckNumber(v[i], f, absl::StrCat(p, "[", i, "]")));
      }
      return absl::OkStatus();
    }
    case FieldKind::kObject:
      return ValidateFields(v, f.object, p);
    case FieldKind::kStringList:
    case FieldKind::kObjectList: {
      const char* what = f.kind == FieldKind::kStringList ? "names" : "entries";
      if (!v.IsSequence()) {
        return absl::InvalidArgumentError(absl::StrCat(p, " must be a list of ", what));
      }
      const int n = static_cast<int>(v.size());
      if ((f.min_items > 0 && n < f.min_items) || (f.max_items > 0 && n > f.max_items)) {
        return absl::InvalidArgumentError(
            absl::StrCat(p, " must list ",
                         f.max_items > 0 ? absl::StrCat(f.min_items, " to ", f.max_items)
                                         : absl::StrCat("at least ", f.min_items),
                         " ", what, ", got ", n));
      }
      std::vector<std::string> seen;
      for (int i = 0; i < n; ++i) {
        const std::string ip = absl::StrCat(p, "[", i, "]");
        if (f.kind == FieldKind::kObjectList) {
          BLENDSIM_RETURN_IF_ERROR(ValidateFields(v[i], f.object, ip));
          continue;
        }
        if (!v[i].IsScalar()) return absl::InvalidArgumentError(ip + " must be a string");
        const std::string text = v[i].as<std::string>();
        if (static_cast<int>(text.size()) < f.min_length) {
          return absl::InvalidArgumentError(ip + " must not be empty");
        }
        if (f.unique_items && std::find(seen.begin(), seen.end(), text) != seen.end()) {
          return absl::InvalidArgumentError(
              absl::StrCat(p, " must be unique: '", text, "' is listed twice"));
        }
        seen.push_back(text);
      }
      return absl::OkStatus();
    }
  }
  return absl::OkStatus();
}

// Every field of an object against the schema's table (study_schema.cc): unknown keys, values
// out of range, and the object's rules (a categorical factor has levels, no low / high).
absl::Status ValidateFields(const YAML::Node& node, const std::string& object,
                            const std::string& path) {
  BLENDSIM_RETURN_IF_ERROR(CheckKeys(node, path, StudyFieldNames(object)));
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    BLENDSIM_RETURN_IF_ERROR(
        ValidateValue(kv.second, *FindStudyField(object, key), FieldPath(path, key)));
  }
  for (const StudyRule& r : StudyRules(object)) {
    const bool when =
        node[r.field] && node[r.field].IsScalar() && node[r.field].as<std::string>() == r.value;
    const std::string condition = absl::StrCat("(", r.field, ": ", r.value, ")");
    for (const std::string& f : when ? r.then_required : r.else_required) {
      if (!node[f]) {
        return absl::InvalidArgumentError(absl::StrCat(FieldPath(path, f), " is missing",
                                                       when ? absl::StrCat(" ", condition) : ""));
      }
    }
    for (const std::string& f : when ? r.then_forbidden : r.else_forbidden) {
      if (node[f]) {
        return absl::InvalidArgumentError(
            absl::StrCat(FieldPath(path, f), " does not apply ",
                         when ? absl::StrCat("with ", r.field, ": ", r.value)
                              : absl::StrCat("unless ", r.field, ": ", r.value)));
      }
    }
  }
  return absl::OkStatus();
}

// "P.upper must be > lower (L), got U" where both are given and not ordered.
absl::Status CheckOrdered(double lower, double upper, const std::string& path) {
  if (std::isfinite(lower) && std::isfinite(upper) && !(upper > lower)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s.upper must be > lower (%g), got %g", path, lower, upper));
  }
  return absl::OkStatus();
}

absl::Status ReadGoal(const YAML::Node& node, const std::string& path, ResponseSpec* spec) {
  if (!node["goal"]) return absl::OkStatus();
  BLENDSIM_ASSIGN_OR_RETURN(std::string g, YamlAs<std::string>(node["goal"], path + ".goal"));
  auto goal = ParseGoal(g);
  if (!goal.ok()) {
    return absl::InvalidArgumentError(path + ".goal: " + std::string(goal.status().message()));
  }
  spec->goal = *goal;
  return absl::OkStatus();
}

absl::Status ReadDesirabilityFields(const YAML::Node& node, const std::string& path,
                                    ResponseSpec* spec) {
  BLENDSIM_RETURN_IF_ERROR(ReadGoal(node, path, spec));
  BLENDSIM_RETURN_IF_ERROR(ReadNumber(node, "lower", path, &spec->desirability_lower));
  BLENDSIM_RETURN_IF_ERROR(ReadNumber(node, "upper", path, &spec->desirability_upper));
  BLENDSIM_RETURN_IF_ERROR(ReadNumber(node, "target", path, &spec->target));
  BLENDSIM_RETURN_IF_ERROR(ReadNumber(node, "weight", path, &spec->weight));
  BLENDSIM_RETURN_IF_ERROR(ReadNumber(node, "importance", path, &spec->importance));
  BLENDSIM_RETURN_IF_ERROR(CheckOrdered(spec->desirability_lower, spec->desirability_upper, path));
  if (spec->goal == Goal::kTarget) {
    if (!node["target"])
      return absl::InvalidArgumentError(path + ".target is missing (goal: target)");
    if (!(spec->target >= spec->desirability_lower && spec->target <= spec->desirability_upper)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s.target must be in [lower, upper] = [%g, %g], got %g", path,
                          spec->desirability_lower, spec->desirability_upper, spec->target));
    }
  }
  spec->has_desirability = true;
  return absl::OkStatus();
}

// YAML study file (docs/qbd.md "Study file"):
//   data: table3_box_behnken.csv        # relative to the YAML file
//   factors:
//     - {column: fill_level_pct, low: 30, high: 70, label: "fill level [%]"}  # figures' label
//     - {column: speed_rpm, low: 15, high: 25, range: [18, 22]}   # search only 18..22
//     - {column: time_min, low: 9, high: 24, fixed: 24}           # held at 24
//   responses:
//     - column: cu_pct
//       model: "x1,x2,x3,x1x3,x2x3"
//       specification: {upper: 5}                          # space, par: acceptance limits
//       desirability: {goal: minimize, lower: 0, upper: 5}  # optimize, desirability
// The previous format put goal, lower, upper, target, weight and importance directly in a
// response, and lower/upper served as desirability bounds in optimize and as specification
// limits in space. It is still read with that meaning (both), with a deprecation warning.
absl::Status ReadStudyYaml(const std::string& path, std::string* data_path, Study* study) {
  BLENDSIM_ASSIGN_OR_RETURN(YAML::Node root, LoadYaml(path));
  BLENDSIM_RETURN_IF_ERROR(CheckKeys(root, path, StudyFieldNames("study")));
  BLENDSIM_RETURN_IF_ERROR(ValidateFields(root, "study", ""));
  if (const YAML::Node components = root["components"]) {
    if (!components.IsSequence()) {
      return absl::InvalidArgumentError("components must be a list of {column, lower, upper}");
    }
    for (size_t i = 0; i < components.size(); ++i) {
      const std::string cp = absl::StrCat("components[", i, "]");
      const YAML::Node c = components[i];
      BLENDSIM_RETURN_IF_ERROR(CheckKeys(c, cp, StudyFieldNames("component")));
      if (!c["column"]) return absl::InvalidArgumentError(cp + ".column is missing");
      MixtureComponent component;
      BLENDSIM_ASSIGN_OR_RETURN(component.name, YamlAs<std::string>(c["column"], cp + ".column"));
      BLENDSIM_RETURN_IF_ERROR(ReadNumber(c, "lower", cp, &component.lower));
      BLENDSIM_RETURN_IF_ERROR(ReadNumber(c, "upper", cp, &component.upper));
      BLENDSIM_RETURN_IF_ERROR(CheckOrdered(component.lower, component.upper, cp));
      study->components.push_back(component);
    }
  }
  BLENDSIM_RETURN_IF_ERROR(ReadNumber(root, "total", "study", &study->mixture_total));
  if (root["total"] && !root["components"]) {
    return absl::InvalidArgumentError(
        "total: the mixture total applies to a mixture study; give components");
  }
  if (const YAML::Node blocks = root["blocks"]) {
    BLENDSIM_RETURN_IF_ERROR(CheckKeys(blocks, "blocks", StudyFieldNames("blocks")));
    if (!blocks["column"]) return absl::InvalidArgumentError("blocks.column is missing");
    BLENDSIM_ASSIGN_OR_RETURN(study->block_column,
                              YamlAs<std::string>(blocks["column"], "blocks.column"));
  }
  if (root["data"] && data_path->empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(std::string data, YamlAs<std::string>(root["data"], "data"));
    const std::filesystem::path p(data);
    *data_path = p.is_absolute() ? data : (std::filesystem::path(path).parent_path() / p).string();
  }
  if (const YAML::Node factors = root["factors"]) {
    for (size_t i = 0; i < factors.size(); ++i) {
      const std::string fp = absl::StrCat("factors[", i, "]");
      const YAML::Node f = factors[i];
      BLENDSIM_RETURN_IF_ERROR(CheckKeys(f, fp, StudyFieldNames("factor")));
      const YAML::Node name = f["column"] ? f["column"] : f["name"];
      if (!name) return absl::InvalidArgumentError(fp + ".column is missing");
      Factor factor;
      BLENDSIM_ASSIGN_OR_RETURN(factor.name, YamlAs<std::string>(name, fp + ".column"));
      for (size_t e = 0; e < study->factors.size(); ++e) {
        if (study->factors[e].name == factor.name) {
          return absl::InvalidArgumentError(
              absl::StrCat(fp, ".column '", factor.name, "' is also factors[", e, "].column"));
        }
      }
      std::vector<std::string> levels;
      FactorConstraint c;
      if (f["levels"]) {  // type: categorical (ValidateFields checked the pairing)
        BLENDSIM_ASSIGN_OR_RETURN(levels,
                                  YamlAs<std::vector<std::string>>(f["levels"], fp + ".levels"));
        factor.low = -1;
        factor.high = 1;
        if (f["fixed"]) {
          BLENDSIM_ASSIGN_OR_RETURN(std::string level,
                                    YamlAs<std::string>(f["fixed"], fp + ".fixed"));
          if (std::find(levels.begin(), levels.end(), level) == levels.end()) {
            return absl::InvalidArgumentError(absl::StrCat(fp, ".fixed must be one of the levels ",
                                                           Quoted(levels), ", got '", level, "'"));
          }
          c.level = level;
        }
        study->factors.push_back(factor);
        study->constraints.push_back(c);
        study->factor_levels.push_back(levels);
        std::string label;
        if (f["label"]) {
          BLENDSIM_ASSIGN_OR_RETURN(label, YamlAs<std::string>(f["label"], fp + ".label"));
        }
        study->factor_labels.push_back(label);
        continue;
      }
      BLENDSIM_ASSIGN_OR_RETURN(factor.low, YamlAs<double>(f["low"], fp + ".low"));
      BLENDSIM_ASSIGN_OR_RETURN(factor.high, YamlAs<double>(f["high"], fp + ".high"));
      if (!(factor.high > factor.low)) {
        return absl::InvalidArgumentError(
            absl::StrFormat("%s.high must be > low (%g), got %g", fp, factor.low, factor.high));
      }
      if (f["fixed"]) {
        BLENDSIM_ASSIGN_OR_RETURN(double v, YamlAs<double>(f["fixed"], fp + ".fixed"));
        c.fixed = v;
      }
      if (f["range"]) {
        BLENDSIM_ASSIGN_OR_RETURN(auto v, YamlAs<std::vector<double>>(f["range"], fp + ".range"));
        if (v.size() != 2) {
          return absl::InvalidArgumentError(fp + ".range must be [LOW, HIGH]");
        }
        c.range = std::make_pair(v[0], v[1]);
      }
      std::string label;
      if (f["label"]) {
        BLENDSIM_ASSIGN_OR_RETURN(label, YamlAs<std::string>(f["label"], fp + ".label"));
      }
      study->factors.push_back(factor);
      study->constraints.push_back(c);
      study->factor_labels.push_back(label);
      study->factor_levels.push_back(levels);
    }
  }
  if (const YAML::Node responses = root["responses"]) {
    for (size_t i = 0; i < responses.size(); ++i) {
      const std::string rp = absl::StrCat("responses[", i, "]");
      const YAML::Node r = responses[i];
      static const std::vector<std::string> kOld = {"goal",   "lower",  "upper",
                                                    "target", "weight", "importance"};
      BLENDSIM_RETURN_IF_ERROR(CheckKeys(r, rp, StudyFieldNames("response")));
      ResponseSpec spec;
      BLENDSIM_ASSIGN_OR_RETURN(spec.column, YamlAs<std::string>(r["column"], rp + ".column"));
      if (r["model"]) {
        BLENDSIM_ASSIGN_OR_RETURN(spec.model, YamlAs<std::string>(r["model"], rp + ".model"));
      }
      if (r["label"]) {
        BLENDSIM_ASSIGN_OR_RETURN(spec.label, YamlAs<std::string>(r["label"], rp + ".label"));
      }
      std::vector<std::string> old;
      for (const std::string& k : kOld) {
        if (r[k]) old.push_back(k);
      }
      if (!old.empty() && (r["specification"] || r["desirability"])) {
        return absl::InvalidArgumentError(absl::StrCat(
            rp, ": ", absl::StrJoin(old, ", "),
            " belong inside desirability: {...} (and lower/upper limits inside specification: "
            "{...}); do not mix the two forms"));
      }
      if (const YAML::Node s = r["specification"]) {
        const std::string sp = rp + ".specification";
        BLENDSIM_RETURN_IF_ERROR(CheckKeys(s, sp, StudyFieldNames("specification")));
        BLENDSIM_RETURN_IF_ERROR(ReadNumber(s, "lower", sp, &spec.spec_lower));
        BLENDSIM_RETURN_IF_ERROR(ReadNumber(s, "upper", sp, &spec.spec_upper));
        BLENDSIM_RETURN_IF_ERROR(CheckOrdered(spec.spec_lower, spec.spec_upper, sp));
      }
      if (const YAML::Node d = r["desirability"]) {
        const std::string dp = rp + ".desirability";
        BLENDSIM_RETURN_IF_ERROR(CheckKeys(d, dp, StudyFieldNames("desirability")));
        BLENDSIM_RETURN_IF_ERROR(ReadDesirabilityFields(d, dp, &spec));
      }
      if (!old.empty()) {
        BLENDSIM_RETURN_IF_ERROR(ReadDesirabilityFields(r, rp, &spec));
        spec.spec_lower = spec.desirability_lower;
        spec.spec_upper = spec.desirability_upper;
        study->deprecations.push_back(absl::StrCat(
            path, ": ", rp, ": ", absl::StrJoin(old, ", "),
            " directly in a response are deprecated (lower/upper were a desirability bound in "
            "optimize and a specification limit in space); read as both. Write desirability: "
            "{goal, lower, upper, target, weight, importance} and specification: {lower, "
            "upper}"));
      }
      study->responses.push_back(spec);
    }
  }
  return absl::OkStatus();
}

// COLUMN:LOWER:UPPER specification limits given beside desirability responses.
absl::Status ApplySpecFlag(const std::string& text, Study* study) {
  const std::vector<std::string> p = absl::StrSplit(text, ':');
  if (p.size() != 3 || p[0].empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--spec '", text, "': expected COLUMN:LOWER:UPPER (a limit may be empty), e.g. cu_pct::5"));
  }
  for (ResponseSpec& r : study->responses) {
    if (r.column != p[0]) continue;
    BLENDSIM_ASSIGN_OR_RETURN(r.spec_lower,
                              OptionalNumber(p[1], "--spec " + p[0] + " lower", -kInf));
    BLENDSIM_ASSIGN_OR_RETURN(r.spec_upper,
                              OptionalNumber(p[2], "--spec " + p[0] + " upper", kInf));
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(
      absl::StrCat("--spec '", text, "': ", p[0], " is not one of the responses"));
}

absl::Status ValidateConstraints(const Study& study) {
  for (size_t j = 0; j < study.factors.size(); ++j) {
    const Factor& f = study.factors[j];
    const FactorConstraint& c = study.constraints[j];
    const std::string path = absl::StrCat("factors[", j, "] (", f.name, ")");
    if (!study.factor_levels[j].empty()) {
      if (c.fixed || c.range) {
        return absl::InvalidArgumentError(
            absl::StrCat(path, " is categorical: fix it at a level (one of ",
                         Quoted(study.factor_levels[j]), "); it has no numeric value or range"));
      }
      continue;
    }
    auto inside = [&](double v) { return v >= f.low - 1e-12 && v <= f.high + 1e-12; };
    if (c.fixed && c.range) {
      return absl::InvalidArgumentError(path + ": give fixed or range, not both");
    }
    if (c.fixed && !inside(*c.fixed)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s.fixed must be in the factor's range [%g, %g], got %g", path, f.low,
                          f.high, *c.fixed));
    }
    if (c.range) {
      if (!(c.range->first < c.range->second) || !inside(c.range->first) ||
          !inside(c.range->second)) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s.range must be LOW < HIGH inside the factor's range [%g, %g], got [%g, %g]", path,
            f.low, f.high, c.range->first, c.range->second));
      }
    }
  }
  return absl::OkStatus();
}

double ToCoded(double v, const Factor& f) {
  return (v - (f.high + f.low) / 2) / ((f.high - f.low) / 2);
}

}  // namespace

int ExitFor(const absl::Status& s) {
  switch (s.code()) {
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kOutOfRange:
    case absl::StatusCode::kFailedPrecondition:
      return 3;
    case absl::StatusCode::kNotFound:
      return 4;
    default:
      return 1;
  }
}

// Runs a command body; maps its Status to the exit code and one line on stderr.
void Run(const std::string& command, int* exit_code, const std::function<absl::Status()>& body) {
  const absl::Status s = body();
  if (s.ok()) {
    *exit_code = 0;
    return;
  }
  std::cerr << "blendsim qbd " << command << ": " << s.message() << "\n";
  *exit_code = ExitFor(s);
}

absl::StatusOr<YAML::Node> LoadYaml(const std::string& path) {
  if (!std::filesystem::exists(path))
    return absl::NotFoundError(absl::StrCat("cannot read ", path));
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", e.what()));
  }
}

absl::StatusOr<int> FindFactor(const std::vector<Factor>& factors, const std::string& name,
                               const std::string& flag) {
  std::vector<int> prefix;
  for (size_t j = 0; j < factors.size(); ++j) {
    if (factors[j].name == name) return static_cast<int>(j);
    if (!name.empty() && factors[j].name.rfind(name, 0) == 0) prefix.push_back(static_cast<int>(j));
  }
  if (prefix.size() == 1) return prefix[0];
  std::vector<std::string> names;
  for (const Factor& f : factors) names.push_back(f.name);
  return absl::InvalidArgumentError(absl::StrCat(
      flag, ": '", name, "' ", prefix.empty() ? "is not a factor" : "names several factors",
      " (factors: ", absl::StrJoin(names, ", "), ")"));
}

absl::StatusOr<Study> LoadStudy(const StudyFlags& flags, ResponseFlagKind kind) {
  Study study;
  std::string data_path = flags.data;
  if (!flags.study_yaml.empty()) {
    BLENDSIM_RETURN_IF_ERROR(ReadStudyYaml(flags.study_yaml, &data_path, &study));
  }
  if (!flags.factors.empty()) {
    study.factors.clear();
    study.constraints.clear();
    study.factor_labels.clear();
    study.factor_levels.clear();
  }
  for (const std::string& f : flags.factors) {
    std::vector<std::string> levels;
    BLENDSIM_ASSIGN_OR_RETURN(Factor factor, ParseFactorFlag(f, &levels));
    study.factors.push_back(factor);
    study.constraints.emplace_back();
    study.factor_labels.emplace_back();
    study.factor_levels.push_back(levels);
  }
  if (!flags.responses.empty()) study.responses.clear();
  for (const std::string& r : flags.responses) {
    BLENDSIM_ASSIGN_OR_RETURN(ResponseSpec spec, ParseResponseFlag(r, kind));
    study.responses.push_back(spec);
  }
  for (const std::string& s : flags.specs) BLENDSIM_RETURN_IF_ERROR(ApplySpecFlag(s, &study));
  if (!flags.components.empty()) study.components.clear();
  for (const std::string& c : flags.components) {
    BLENDSIM_ASSIGN_OR_RETURN(MixtureComponent component, ParseComponentFlag(c));
    study.components.push_back(component);
  }
  if (!flags.block_column.empty()) study.block_column = flags.block_column;
  if (kind != ResponseFlagKind::kColumnOnly &&
      (!study.components.empty() || !study.block_column.empty())) {
    return absl::InvalidArgumentError(absl::StrCat(
        study.components.empty() ? "blocks" : "components",
        ": mixture and blocked studies are fitted by `qbd fit` only; optimize, desirability, "
        "space and par take process factors without blocks"));
  }
  if (HasCategorical(study) && (!study.components.empty() || !study.block_column.empty())) {
    return absl::InvalidArgumentError(
        absl::StrCat(study.components.empty() ? "blocks" : "components",
                     ": categorical factors are not provided in mixture and blocked fits; give "
                     "numeric process factors"));
  }
  if (!study.components.empty() && !study.block_column.empty()) {
    return absl::InvalidArgumentError(
        "blocks: a blocked mixture fit is not provided; give components or blocks, not both");
  }
  if (data_path.empty()) {
    return absl::InvalidArgumentError("no data: give DATA.csv or --study FILE.yaml with 'data:'");
  }
  if (study.factors.empty() && study.components.empty()) {
    return absl::InvalidArgumentError("no factors: give --factor COLUMN:LOW:HIGH for each factor");
  }
  if (!study.factors.empty()) BLENDSIM_RETURN_IF_ERROR(ValidateFactors(study.factors));
  BLENDSIM_RETURN_IF_ERROR(StudyCoding(study).status());
  if (!study.components.empty()) {
    auto pc = LPseudoComponents(study.components);
    if (!pc.ok()) return pc.status();
  }
  for (const std::string& text : flags.fixes) {
    const std::vector<std::string> p = absl::StrSplit(text, '=');
    if (p.size() != 2) {
      return absl::InvalidArgumentError(
          absl::StrCat("--fix '", text, "': expected COLUMN=VALUE, e.g. time_min=24"));
    }
    BLENDSIM_ASSIGN_OR_RETURN(int j, FindFactor(study.factors, p[0], "--fix"));
    if (!study.factor_levels[j].empty()) {
      const ModelFactor mf{study.factors[j].name, study.factor_levels[j]};
      BLENDSIM_RETURN_IF_ERROR(LevelIndex(mf, p[1], "--fix").status());
      study.constraints[j] = FactorConstraint{.level = p[1]};
      continue;
    }
    BLENDSIM_ASSIGN_OR_RETURN(double v, ParseNumber(p[1], "--fix " + p[0]));
    study.constraints[j] = FactorConstraint{.fixed = v};
  }
  for (const std::string& text : flags.ranges) {
    const std::vector<std::string> p = absl::StrSplit(text, absl::ByAnyChar("=:"));
    if (p.size() != 3) {
      return absl::InvalidArgumentError(
          absl::StrCat("--range '", text, "': expected COLUMN=LOW:HIGH, e.g. speed_rpm=18:22"));
    }
    BLENDSIM_ASSIGN_OR_RETURN(int j, FindFactor(study.factors, p[0], "--range"));
    BLENDSIM_ASSIGN_OR_RETURN(double lo, ParseNumber(p[1], "--range " + p[0] + " low"));
    BLENDSIM_ASSIGN_OR_RETURN(double hi, ParseNumber(p[2], "--range " + p[0] + " high"));
    study.constraints[j] = FactorConstraint{.range = std::make_pair(lo, hi)};
  }
  BLENDSIM_RETURN_IF_ERROR(ValidateConstraints(study));
  BLENDSIM_ASSIGN_OR_RETURN(study.data, ReadCsv(data_path));
  return study;
}

void PrintDeprecations(const Study& study) {
  for (const std::string& d : study.deprecations) std::cerr << "WARNING: " << d << "\n";
}

absl::StatusOr<LevelPlotChoice> ChooseLevelPlot(const Study& study, const std::string& axes,
                                                const std::string& at) {
  LevelPlotChoice choice;
  choice.only.resize(study.factors.size());
  if (!at.empty()) {
    std::vector<bool> named;
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd point, ActualPointToPoint(at, study, "--at", &named));
    for (size_t j = 0; j < study.factors.size(); ++j) {
      if (named[j] && !study.factor_levels[j].empty()) choice.only[j] = static_cast<int>(point(j));
    }
    choice.at = NumericPointText(study, point, named);
  }
  std::vector<int> numeric_number(study.factors.size(), 0);
  int numeric = 0;
  for (size_t j = 0; j < study.factors.size(); ++j) {
    if (study.factor_levels[j].empty()) numeric_number[j] = ++numeric;
  }
  if (!axes.empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(auto ax, ParseAxes(axes, static_cast<int>(study.factors.size())));
    for (int a : {ax.first, ax.second}) {
      if (!study.factor_levels[a].empty()) {
        return absl::InvalidArgumentError(absl::StrCat(
            "--axes: x", a + 1, " (", study.factors[a].name,
            ") is categorical: it cannot be an axis of the map (a map is drawn per level)"));
      }
    }
    choice.axes = absl::StrCat(numeric_number[ax.first], ",", numeric_number[ax.second]);
  }
  return choice;
}

bool LevelChosen(const Study& study, const LevelPlotChoice& choice, const LevelSlice& slice) {
  size_t c = 0;
  for (size_t j = 0; j < study.factors.size(); ++j) {
    if (study.factor_levels[j].empty()) continue;
    if (choice.only[j] && *choice.only[j] != slice.levels[c]) return false;
    ++c;
  }
  return true;
}

absl::Status RefuseCategorical(const Study& study, const std::string& what) {
  for (size_t j = 0; j < study.factors.size(); ++j) {
    if (study.factor_levels[j].empty()) continue;
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": factors[", j, "] (", study.factors[j].name,
                     ") is categorical; this takes numeric factors only (fit, optimize, "
                     "desirability and space take categorical factors)"));
  }
  return absl::OkStatus();
}

bool HasCategorical(const Study& study) {
  return std::any_of(study.factor_levels.begin(), study.factor_levels.end(),
                     [](const std::vector<std::string>& l) { return !l.empty(); });
}

absl::StatusOr<FactorCoding> StudyCoding(const Study& study) {
  std::vector<ModelFactor> factors;
  for (size_t j = 0; j < study.factors.size(); ++j) {
    factors.push_back({study.factors[j].name, study.factor_levels[j]});
  }
  return MakeFactorCoding(std::move(factors));
}

absl::StatusOr<Eigen::MatrixXd> StudyPoints(const Study& study) {
  const size_t n = study.data.rows.size();
  Eigen::MatrixXd points(n, study.factors.size());
  for (size_t j = 0; j < study.factors.size(); ++j) {
    const Factor& f = study.factors[j];
    const std::vector<std::string>& levels = study.factor_levels[j];
    if (levels.empty()) {
      BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd v, study.data.Numeric(f.name));
      points.col(j) = ActualToCoded(v, {f});
      continue;
    }
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<std::string> text, study.data.Text(f.name));
    for (size_t i = 0; i < n; ++i) {
      const auto it = std::find(levels.begin(), levels.end(), text[i]);
      if (it == levels.end()) {
        return absl::InvalidArgumentError(
            absl::StrCat(study.data.source, " row ", i + 1, ": ", f.name, " '", text[i],
                         "' is not one of its levels ", Quoted(levels)));
      }
      points(i, j) = static_cast<double>(it - levels.begin());
    }
  }
  return points;
}

absl::StatusOr<Eigen::MatrixXd> StudyFitCoordinates(const Study& study) {
  if (!HasCategorical(study)) return StudyCoded(study);
  BLENDSIM_ASSIGN_OR_RETURN(FactorCoding coding, StudyCoding(study));
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd points, StudyPoints(study));
  return DesignCoordinates(coding, points);
}

absl::StatusOr<Eigen::MatrixXd> StudyCoded(const Study& study) {
  BLENDSIM_RETURN_IF_ERROR(RefuseCategorical(study, "factors"));
  Eigen::MatrixXd actual(study.data.rows.size(), study.factors.size());
  for (size_t j = 0; j < study.factors.size(); ++j) {
    BLENDSIM_ASSIGN_OR_RETURN(actual.col(j), study.data.Numeric(study.factors[j].name));
  }
  return ActualToCoded(actual, study.factors);
}

void SearchBox(const Study& study, Eigen::VectorXd* lower, Eigen::VectorXd* upper) {
  const int k = static_cast<int>(study.factors.size());
  *lower = Eigen::VectorXd::Constant(k, -1);
  *upper = Eigen::VectorXd::Constant(k, 1);
  for (int j = 0; j < k; ++j) {
    const FactorConstraint& c = study.constraints[j];
    if (c.fixed) {
      (*lower)(j) = (*upper)(j) = ToCoded(*c.fixed, study.factors[j]);
    } else if (c.range) {
      (*lower)(j) = ToCoded(c.range->first, study.factors[j]);
      (*upper)(j) = ToCoded(c.range->second, study.factors[j]);
    }
  }
}

std::string ConstraintText(const Study& study) {
  std::vector<std::string> parts;
  for (size_t j = 0; j < study.factors.size(); ++j) {
    const FactorConstraint& c = study.constraints[j];
    if (c.fixed) parts.push_back(absl::StrFormat("%s = %g", study.factors[j].name, *c.fixed));
    if (c.range) {
      parts.push_back(absl::StrFormat("%s in [%g, %g]", study.factors[j].name, c.range->first,
                                      c.range->second));
    }
  }
  return absl::StrJoin(parts, ", ");
}

absl::StatusOr<FittedResponse> FitOne(const Study& study, const Eigen::MatrixXd& coded,
                                      const ResponseSpec& response, const FitChoice& choice,
                                      const ResponseTransform& transform) {
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd y, study.data.Numeric(response.column));
  if (!transform.IsNone()) {
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      if (!(y(i) > 0)) {
        return absl::InvalidArgumentError(
            absl::StrCat("response ", response.column, ": the ", TransformName(transform),
                         " transform needs positive values; row ", i + 1, " is ", y(i)));
      }
      y(i) = transform.Apply(y(i));
    }
  }
  auto terms = ParseModel(response.model, static_cast<int>(study.factors.size()));
  if (!terms.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("response ", response.column, ": ", terms.status().message()));
  }
  auto with_column = [&](const absl::Status& s) {
    return absl::Status(s.code(), absl::StrCat("response ", response.column, ": ", s.message()));
  };
  StepwiseOptions o;
  o.fit = FitOptions{choice.confidence};
  o.hierarchical = !choice.no_hierarchy;
  const bool select = !choice.stepwise.empty() || choice.eliminate > 0;
  if (!choice.stepwise.empty()) {
    auto d = ParseStepwiseDirection(choice.stepwise);
    if (!d.ok()) return d.status();
    auto c = ParseStepwiseCriterion(choice.criterion);
    if (!c.ok()) return c.status();
    o.direction = *d;
    o.criterion = *c;
    o.alpha_enter = choice.alpha_enter;
    o.alpha_remove = choice.alpha_remove;
  } else if (choice.eliminate > 0) {
    o.direction = StepwiseDirection::kBackward;
    o.alpha_remove = choice.eliminate;
  }
  if (HasCategorical(study)) {
    BLENDSIM_ASSIGN_OR_RETURN(FactorCoding coding, StudyCoding(study));
    auto model = ExpandModel(coding, *terms);
    if (!model.ok()) return with_column(model.status());
    if (select) {
      // A categorical term's columns enter and leave together (StepwiseCategorical).
      auto r = StepwiseCategorical(coded, y, coding, *terms, o);
      if (!r.ok()) return with_column(r.status());
      model = ExpandModel(coding, r->terms);
      if (!model.ok()) return with_column(model.status());
      ResponseSurfaceFit fit = r->fit;
      return FittedResponse{std::move(fit), std::move(*r), std::move(*model)};
    }
    auto fit = FitCategorical(*model, coded, y, o.fit);
    if (!fit.ok()) return with_column(fit.status());
    return FittedResponse{std::move(*fit), std::nullopt, std::move(*model)};
  }
  if (!select) {
    auto fit = FitResponseSurface(coded, y, *terms, o.fit);
    if (!fit.ok()) return with_column(fit.status());
    return FittedResponse{std::move(*fit), std::nullopt};
  }
  auto r = Stepwise(coded, y, *terms, o);
  if (!r.ok()) return with_column(r.status());
  ResponseSurfaceFit fit = r->fit;
  return FittedResponse{std::move(fit), std::move(*r)};
}

void PrintStepwise(std::ostream& out, const std::string& response, const FitChoice& choice,
                   const StepwiseResult& r) {
  const bool by_p = choice.criterion == "p" || choice.stepwise.empty();
  const std::string direction = choice.stepwise.empty() ? "backward" : choice.stepwise;
  out << "Stepwise selection for " << response << ": " << direction << " by "
      << (by_p ? "p" : "AICc");
  if (by_p) {
    if (direction != "backward") out << ", alpha to enter " << choice.alpha_enter;
    if (direction != "forward") {
      out << ", alpha to remove "
          << (choice.stepwise.empty() ? choice.eliminate : choice.alpha_remove);
    }
  }
  out << (choice.no_hierarchy ? ", hierarchy off"
                              : ", hierarchy kept (a term stays while a model term contains it, "
                                "and enters after the scope terms it contains)")
      << "\n";
  if (r.steps.empty()) out << "  no step: the starting model stands\n";
  for (size_t s = 0; s < r.steps.size(); ++s) {
    const StepwiseStep& st = r.steps[s];
    out << absl::StrFormat("  step %d: %s %s (%s; AICc %.4f -> %.4f)\n", s + 1,
                           st.entered ? "entered" : "removed", st.term, st.reason, st.aicc_before,
                           st.aicc_after);
  }
  for (const std::string& h : r.held_by_hierarchy) out << "  " << h << "\n";
  out << "  stopped: " << r.stop_reason << "\n\n";
}

namespace {

// The items of a `NAME=VALUE,...` point: calls set(j, VALUE) for each, in order, refusing a
// malformed item, an unknown name and a factor given twice; the factors named.
absl::StatusOr<std::vector<bool>> ParseNamedValues(
    const std::string& text, const std::vector<Factor>& factors, const std::string& flag,
    const std::function<absl::Status(int, const std::string&)>& set) {
  std::vector<bool> seen(factors.size(), false);
  for (absl::string_view item : absl::StrSplit(text, ',')) {
    const std::vector<std::string> p = absl::StrSplit(item, '=');
    if (p.size() != 2) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, " '", text, "': expected NAME=VALUE,... or v1,v2,..."));
    }
    BLENDSIM_ASSIGN_OR_RETURN(
        int j, FindFactor(factors, std::string(absl::StripAsciiWhitespace(p[0])), flag));
    if (seen[j]) {
      return absl::InvalidArgumentError(absl::StrCat(flag, ": ", factors[j].name, " given twice"));
    }
    seen[j] = true;
    BLENDSIM_RETURN_IF_ERROR(set(j, p[1]));
  }
  return seen;
}

}  // namespace

absl::StatusOr<Eigen::VectorXd> ActualPointToCoded(const std::string& text,
                                                   const std::vector<Factor>& factors,
                                                   const std::string& flag) {
  const int k = static_cast<int>(factors.size());
  Eigen::MatrixXd row(1, k);
  if (text.find('=') != std::string::npos) {
    for (int j = 0; j < k; ++j) row(0, j) = (factors[j].low + factors[j].high) / 2;
    BLENDSIM_RETURN_IF_ERROR(
        ParseNamedValues(text, factors, flag, [&](int j, const std::string& v) -> absl::Status {
          BLENDSIM_ASSIGN_OR_RETURN(row(0, j), ParseNumber(v, flag + " " + factors[j].name));
          return absl::OkStatus();
        }).status());
  } else {
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> v, ParseNumberList(text, flag));
    if (static_cast<int>(v.size()) != k) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, " '", text, "': give ", k, " comma-separated values (actual units)"));
    }
    row = Eigen::Map<Eigen::RowVectorXd>(v.data(), k);
  }
  return Eigen::VectorXd(ActualToCoded(row, factors).row(0).transpose());
}

absl::StatusOr<Eigen::VectorXd> ActualPointToPoint(const std::string& text, const Study& study,
                                                   const std::string& flag,
                                                   std::vector<bool>* named) {
  const std::vector<Factor>& factors = study.factors;
  const int k = static_cast<int>(factors.size());
  Eigen::VectorXd point(k);
  std::vector<bool> seen(k, false);
  auto value = [&](int j, const std::string& v) -> absl::Status {
    const std::string item = std::string(absl::StripAsciiWhitespace(v));
    if (study.factor_levels[j].empty()) {
      BLENDSIM_ASSIGN_OR_RETURN(double a, ParseNumber(item, flag + " " + factors[j].name));
      point(j) = ToCoded(a, factors[j]);
    } else {
      const ModelFactor mf{factors[j].name, study.factor_levels[j]};
      BLENDSIM_ASSIGN_OR_RETURN(int level, LevelIndex(mf, item, flag));
      point(j) = level;
    }
    seen[j] = true;
    return absl::OkStatus();
  };
  if (text.find('=') != std::string::npos) {
    BLENDSIM_RETURN_IF_ERROR(ParseNamedValues(text, factors, flag, value).status());
  } else {
    const std::vector<std::string> v = absl::StrSplit(text, ',');
    if (static_cast<int>(v.size()) != k) {
      return absl::InvalidArgumentError(absl::StrCat(
          flag, " '", text, "': give ", k,
          " comma-separated values (actual units; a level name for a categorical factor)"));
    }
    for (int j = 0; j < k; ++j) BLENDSIM_RETURN_IF_ERROR(value(j, v[j]));
  }
  for (int j = 0; j < k; ++j) {
    if (seen[j]) continue;
    if (!study.factor_levels[j].empty() && named == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat(flag, " '", text, "': give the level of ",
                                                     factors[j].name, " (one of ",
                                                     Quoted(study.factor_levels[j]), ")"));
    }
    point(j) = 0;  // a numeric factor not named: its centre; a categorical one: not used
  }
  if (named != nullptr) *named = seen;
  return point;
}

std::string NumericPointText(const Study& study, const Eigen::VectorXd& point,
                             const std::vector<bool>& named) {
  std::vector<std::string> parts;
  for (size_t j = 0; j < study.factors.size(); ++j) {
    if (!study.factor_levels[j].empty() || !named[j]) continue;
    const Factor& f = study.factors[j];
    parts.push_back(absl::StrFormat("%s=%.17g", f.name,
                                    point(j) * (f.high - f.low) / 2 + (f.high + f.low) / 2));
  }
  return absl::StrJoin(parts, ",");
}

absl::StatusOr<std::vector<LevelSlice>> LevelSlices(const Study& study,
                                                    const std::vector<FittedResponse>& fitted,
                                                    const std::vector<std::optional<int>>& only) {
  if (!HasCategorical(study)) {
    LevelSlice s{.study = study};
    BLENDSIM_ASSIGN_OR_RETURN(s.coded, StudyCoded(study));
    for (const FittedResponse& r : fitted) s.fits.push_back(r.fit);
    return std::vector<LevelSlice>{std::move(s)};
  }
  BLENDSIM_ASSIGN_OR_RETURN(FactorCoding coding, StudyCoding(study));
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd points, StudyPoints(study));
  // The wanted level of each categorical factor (-1: all).
  std::vector<int> cat, wanted;
  for (size_t j = 0; j < study.factors.size(); ++j) {
    if (study.factor_levels[j].empty()) continue;
    cat.push_back(static_cast<int>(j));
    int w = -1;
    if (study.constraints[j].level) {
      const ModelFactor mf{study.factors[j].name, study.factor_levels[j]};
      BLENDSIM_ASSIGN_OR_RETURN(w, LevelIndex(mf, *study.constraints[j].level, "fixed"));
    }
    if (j < only.size() && only[j]) w = *only[j];
    wanted.push_back(w);
  }
  Study numeric = study;
  numeric.factors.clear();
  numeric.constraints.clear();
  numeric.factor_labels.clear();
  numeric.factor_levels.clear();
  std::vector<int> numeric_columns;
  for (size_t j = 0; j < study.factors.size(); ++j) {
    if (!study.factor_levels[j].empty()) continue;
    numeric.factors.push_back(study.factors[j]);
    numeric.constraints.push_back(study.constraints[j]);
    numeric.factor_labels.push_back(study.factor_labels[j]);
    numeric.factor_levels.emplace_back();
    numeric_columns.push_back(static_cast<int>(j));
  }
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<std::vector<int>> combinations, LevelCombinations(coding));
  std::vector<LevelSlice> slices;
  for (const std::vector<int>& levels : combinations) {
    bool keep = true;
    for (size_t c = 0; c < cat.size(); ++c)
      keep = keep && (wanted[c] < 0 || wanted[c] == levels[c]);
    if (!keep) continue;
    LevelSlice s{.levels = levels, .text = LevelCombinationText(coding, levels), .study = numeric};
    std::vector<int> rows;
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
      bool at = true;
      for (size_t c = 0; c < cat.size(); ++c)
        at = at && std::lround(points(i, cat[c])) == levels[c];
      if (at) rows.push_back(static_cast<int>(i));
    }
    s.coded.resize(static_cast<Eigen::Index>(rows.size()), coding.num_numeric);
    for (size_t r = 0; r < rows.size(); ++r) {
      for (size_t n = 0; n < numeric_columns.size(); ++n) {
        s.coded(r, n) = points(rows[r], numeric_columns[n]);
      }
    }
    for (const FittedResponse& r : fitted)
      s.fits.push_back(LevelFit(*r.categorical, r.fit, levels));
    slices.push_back(std::move(s));
  }
  return slices;
}

std::string ModelText(const ResponseSurfaceFit& fit) {
  std::vector<std::string> names;
  for (const Term& t : fit.terms) names.push_back(TermName(t));
  return absl::StrJoin(names, " + ");
}

// The data's `run` column where it has one, else 1..n.
std::vector<std::string> RunLabels(const Table& data) {
  auto run = data.Text("run");
  if (run.ok()) return *run;
  std::vector<std::string> labels;
  for (size_t i = 0; i < data.rows.size(); ++i) labels.push_back(absl::StrCat(i + 1));
  return labels;
}

absl::StatusOr<std::pair<int, int>> ParseAxes(const std::string& text, int k) {
  const std::vector<std::string> p = absl::StrSplit(text, ',');
  int a = 0, b = 0;
  if (p.size() != 2 || !absl::SimpleAtoi(p[0], &a) || !absl::SimpleAtoi(p[1], &b) || a < 1 ||
      b < 1 || a > k || b > k || a == b) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--axes '", text, "': give two different factor numbers in [1, ", k, "], e.g. 1,2"));
  }
  return std::make_pair(a - 1, b - 1);
}

absl::StatusOr<SliceGrid> MakeGrid(const Study& study, const std::string& axes,
                                   const std::string& at, int points) {
  const std::vector<Factor>& factors = study.factors;
  const int k = static_cast<int>(factors.size());
  if (k < 2) return absl::InvalidArgumentError("a two-factor map needs at least two factors");
  BLENDSIM_ASSIGN_OR_RETURN(auto ax, ParseAxes(axes, k));
  SliceGrid grid;
  grid.axis_x = ax.first;
  grid.axis_y = ax.second;
  Eigen::VectorXd lower, upper;
  SearchBox(study, &lower, &upper);
  for (int axis : {grid.axis_x, grid.axis_y}) {
    if (study.constraints[axis].fixed) {
      return absl::InvalidArgumentError(absl::StrCat(
          factors[axis].name, " is fixed: it cannot be an axis of the map (choose --axes)"));
    }
  }
  grid.x_low = lower(grid.axis_x);
  grid.x_high = upper(grid.axis_x);
  grid.y_low = lower(grid.axis_y);
  grid.y_high = upper(grid.axis_y);
  grid.fixed = (lower + upper) / 2;
  if (!at.empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(grid.fixed, ActualPointToCoded(at, factors, "--at"));
    for (int j = 0; j < k; ++j) {
      if (study.constraints[j].fixed && std::abs(grid.fixed(j) - lower(j)) > 1e-9) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "--at gives %s = %g but it is fixed at %g", factors[j].name,
            ActualAxis(grid.fixed.segment(j, 1), factors[j])(0), *study.constraints[j].fixed));
      }
    }
  }
  if (points < 2 || points > 1001) {
    return absl::InvalidArgumentError(absl::StrCat("--grid must be in [2, 1001], got ", points));
  }
  grid.nx = grid.ny = points;
  return grid;
}

Eigen::VectorXd ActualAxis(const Eigen::VectorXd& coded, const Factor& f) {
  return (coded.array() * (f.high - f.low) / 2 + (f.high + f.low) / 2).matrix();
}

std::string SliceTitle(const std::vector<Factor>& factors, const SliceGrid& grid) {
  std::vector<std::string> fixed;
  for (int j = 0; j < static_cast<int>(factors.size()); ++j) {
    if (j == grid.axis_x || j == grid.axis_y) continue;
    const double v = grid.fixed(j) * (factors[j].high - factors[j].low) / 2 +
                     (factors[j].high + factors[j].low) / 2;
    fixed.push_back(absl::StrFormat("%s = %g", factors[j].name, v));
  }
  return fixed.empty() ? std::string() : absl::StrCat(" at ", absl::StrJoin(fixed, ", "));
}

void AddStudyFlags(CLI::App* cmd, StudyFlags* s, const std::string& response_help) {
  cmd->add_option("data", s->data, "data CSV (one row per run; factor and response columns)");
  cmd->add_option("--study", s->study_yaml,
                  "YAML study file: data, factors [{column, label, low, high, fixed, range} or "
                  "{column, type: categorical, levels, fixed}], "
                  "responses [{column, label, model, specification {lower, upper}, desirability "
                  "{goal, lower, upper, target, weight, importance}}]; label: the figures' axis "
                  "label with unit");
  cmd->add_option("--factor", s->factors,
                  "COLUMN:LOW:HIGH, once per factor in order (x1, x2, ...); coded -1 at LOW, +1 "
                  "at HIGH; COLUMN=LEVEL1,LEVEL2,... for a categorical factor (effect coded)");
  if (!response_help.empty()) cmd->add_option("--response", s->responses, response_help);
}

void AddConstraintFlags(CLI::App* cmd, StudyFlags* s) {
  cmd->add_option("--fix", s->fixes,
                  "COLUMN=VALUE: hold a factor at a value (actual units; a unique prefix of the "
                  "column name will do); repeatable");
  cmd->add_option("--range", s->ranges,
                  "COLUMN=LOW:HIGH: search a factor only over [LOW, HIGH] inside its range; "
                  "repeatable");
}

void AddFitChoice(CLI::App* cmd, FitChoice* c) {
  cmd->add_option("--eliminate", c->eliminate,
                  "backward elimination by p: drop terms while p > ALPHA (e.g. 0.05); 0 = off "
                  "(the same as --stepwise backward --alpha-remove ALPHA)")
      ->check(CLI::Range(0.0, 0.5));
  cmd->add_option("--stepwise", c->stepwise,
                  "select terms from the model: forward (from the intercept), backward (from the "
                  "whole model) or both; prints every step and its reason")
      ->check(CLI::IsMember({"forward", "backward", "both"}));
  cmd->add_option("--criterion", c->criterion,
                  "stepwise criterion: p (t-test p value) or aicc (default p)")
      ->check(CLI::IsMember({"p", "aicc"}));
  cmd->add_option("--alpha-enter", c->alpha_enter, "stepwise alpha to enter (default 0.05)")
      ->check(CLI::Range(0.0001, 0.5));
  cmd->add_option("--alpha-remove", c->alpha_remove, "stepwise alpha to remove (default 0.10)")
      ->check(CLI::Range(0.0001, 0.5));
  cmd->add_flag("--no-hierarchy", c->no_hierarchy,
                "let selection drop a term that a kept higher-order term contains, or enter one "
                "before the terms it contains");
  cmd->add_option("--confidence", c->confidence, "interval level, in (0.5, 1) (default 0.95)")
      ->check(CLI::Range(0.5, 0.9999));
}

}  // namespace blendsim::qbd::cli
