// The study file's fields, one table per object: the reader (study.cc) refuses any key not in
// its table, and `qbd schema` prints the same tables as a JSON Schema (draft 2020-12), so the
// two cannot disagree. To add a field: a row here, then read it in ReadStudyYaml.
#ifndef BLENDSIM_QBD_CLI_STUDY_SCHEMA_H_
#define BLENDSIM_QBD_CLI_STUDY_SCHEMA_H_

#include <string>
#include <vector>

namespace blendsim::qbd::cli {

enum class FieldKind {
  kString,
  kNumber,
  kNumberPair,  // [low, high]
  kObject,      // described by `object` (a table name below)
  kObjectList,  // a list of `object`
};

struct StudyField {
  const char* name = "";
  FieldKind kind = FieldKind::kString;
  const char* description = "";
  const char* object = "";  // kObject, kObjectList: "factor", "component", ...
  bool required = false;
  bool deprecated = false;
};

// The fields of `object`: "study" (the root), "factor", "component", "blocks", "response",
// "specification", "desirability". Empty for an unknown name.
const std::vector<StudyField>& StudyFields(const std::string& object);
std::vector<std::string> StudyFieldNames(const std::string& object);

// The JSON Schema of the study YAML (one line).
std::string StudySchemaJson();

}  // namespace blendsim::qbd::cli

#endif  // BLENDSIM_QBD_CLI_STUDY_SCHEMA_H_
