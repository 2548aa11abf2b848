// The study file's fields, one table per object: the reader (study.cc) refuses any key not in
// its table and any value outside the row's range, and `qbd schema` prints the same tables as
// a JSON Schema (draft 2020-12: type, enum, minimum / maximum / exclusiveMinimum /
// exclusiveMaximum, minItems / maxItems / uniqueItems, minLength, required, if-then-else), so
// the two cannot disagree. Relations between fields (low < high, fixed inside [low, high],
// lower < upper) are beyond JSON Schema: the reader checks them and the descriptions say so.
// To add a field: a row here (with its range), then read it in ReadStudyYaml.
#ifndef BLENDSIM_QBD_CLI_STUDY_SCHEMA_H_
#define BLENDSIM_QBD_CLI_STUDY_SCHEMA_H_

#include <limits>
#include <string>
#include <vector>

namespace blendsim::qbd::cli {

enum class FieldKind {
  kString,
  kNumber,
  kNumberPair,      // [low, high]
  kObject,          // described by `object` (a table name below)
  kObjectList,      // a list of `object`
  kStringList,      // a list of strings (a categorical factor's levels)
  kNumberOrString,  // a number, or a string (a categorical factor's fixed level)
};

struct StudyField {
  const char* name = "";
  FieldKind kind = FieldKind::kString;
  const char* description = "";
  const char* object = "";  // kObject, kObjectList: "factor", "component", ...
  bool required = false;
  bool deprecated = false;
  // kNumber, kNumberPair (each element), kNumberOrString (a number): the allowed range,
  // each end inclusive unless marked exclusive; numbers must also be finite.
  double minimum = -std::numeric_limits<double>::infinity();
  double maximum = std::numeric_limits<double>::infinity();
  bool exclusive_minimum = false;
  bool exclusive_maximum = false;
  std::vector<std::string> choices = {};  // kString: the allowed values; empty = any
  int min_length = 0;                     // kString, kStringList items: at least this long
  int min_items = 0;                      // lists: at least / at most this many (0: no limit)
  int max_items = 0;
  bool unique_items = false;
};

// A field that, when `field` equals `value`, makes other fields required or forbidden (else
// the other lists apply): a categorical factor has levels and no low / high.
struct StudyRule {
  const char* field = "";
  const char* value = "";
  std::vector<std::string> then_required = {};
  std::vector<std::string> then_forbidden = {};
  std::vector<std::string> else_required = {};
  std::vector<std::string> else_forbidden = {};
};

// The fields of `object`: "study" (the root), "factor", "component", "blocks", "response",
// "specification", "desirability". Empty for an unknown name.
const std::vector<StudyField>& StudyFields(const std::string& object);
std::vector<std::string> StudyFieldNames(const std::string& object);
// The field `name` of `object` (nullptr if none).
const StudyField* FindStudyField(const std::string& object, const std::string& name);
// The rules of `object` (empty for most).
const std::vector<StudyRule>& StudyRules(const std::string& object);
// "in (0, 1]", ">= 1", "> 0" for a field's range; empty when unbounded.
std::string RangeText(const StudyField& field);
// Whether v is finite and inside the field's range.
bool InRange(const StudyField& field, double v);

// The JSON Schema of the study YAML (one line).
std::string StudySchemaJson();

}  // namespace blendsim::qbd::cli

#endif  // BLENDSIM_QBD_CLI_STUDY_SCHEMA_H_
