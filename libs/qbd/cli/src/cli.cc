// The qbd commands only translate: flags and files in, library calls, tables / JSON / PNG out.
// Each command is one file (commands.h); this registers them under `qbd`.
#include "blendsim/qbd/cli.h"

#include "commands.h"

namespace blendsim::qbd {

void AddQbdCommands(CLI::App& app, int* exit_code) {
  CLI::App* qbd = app.add_subcommand("qbd",
                                     "QbD statistics: risk assessment, designs, response "
                                     "surfaces, design and operating spaces, validation");
  qbd->require_subcommand(1);
  cli::AddFmeaCommand(qbd, exit_code);
  cli::AddDesignCommand(qbd, exit_code);
  cli::AddFitCommand(qbd, exit_code);
  cli::AddSchemaCommand(qbd, exit_code);
  cli::AddOptimizeCommand(qbd, exit_code);
  cli::AddDesirabilityCommand(qbd, exit_code);
  cli::AddSpaceCommand(qbd, exit_code);
  cli::AddParCommand(qbd, exit_code);
  cli::AddValidateCommand(qbd, exit_code);
  cli::AddCarrCommand(qbd, exit_code);
}

}  // namespace blendsim::qbd
