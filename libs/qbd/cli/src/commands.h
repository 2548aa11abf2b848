// One registration function per `qbd` command; each command lives in its own file
// (<name>_command.cc) with its flags, computation, text and JSON output and plots.
#ifndef BLENDSIM_QBD_CLI_COMMANDS_H_
#define BLENDSIM_QBD_CLI_COMMANDS_H_

#include <CLI/CLI.hpp>

namespace blendsim::qbd::cli {

void AddFmeaCommand(CLI::App* qbd, int* exit_code);
void AddDesignCommand(CLI::App* qbd, int* exit_code);
void AddFitCommand(CLI::App* qbd, int* exit_code);
void AddSchemaCommand(CLI::App* qbd, int* exit_code);
void AddOptimizeCommand(CLI::App* qbd, int* exit_code);
void AddDesirabilityCommand(CLI::App* qbd, int* exit_code);
void AddSpaceCommand(CLI::App* qbd, int* exit_code);
void AddParCommand(CLI::App* qbd, int* exit_code);
void AddValidateCommand(CLI::App* qbd, int* exit_code);
void AddCarrCommand(CLI::App* qbd, int* exit_code);

}  // namespace blendsim::qbd::cli

#endif  // BLENDSIM_QBD_CLI_COMMANDS_H_
