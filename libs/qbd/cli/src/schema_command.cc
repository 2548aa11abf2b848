// `qbd schema`: the JSON Schema of the study file (study_schema.h).
#include <iostream>
#include <memory>

#include "commands.h"
#include "study_schema.h"

namespace blendsim::qbd::cli {

void AddSchemaCommand(CLI::App* qbd, int* exit_code) {
  CLI::App* cmd = qbd->add_subcommand(
      "schema", "print the JSON Schema (draft 2020-12) of the study YAML that --study reads");
  cmd->callback([exit_code] {
    std::cout << StudySchemaJson() << "\n";
    *exit_code = 0;
  });
}

}  // namespace blendsim::qbd::cli
