// `saegt`: runs `saegt replay` itself and hands every other command line, unchanged, to the full
// tool set (libexec/saegt/saegt, main.cpp). This executable links only the SAEGT core and the
// standard library, so a replay does not load Fast DDS, OMPL, CGAL, Cairo or OpenSSL
// (replay_command.hpp).
#include <unistd.h>
#include <cerrno>
#include <cstring>
#include <string>

#include "parse.hpp"
#include "paths.hpp"
#include "replay_command.hpp"

int main(int argc, char** argv) {
  if (saegt::cli::command_word(argc, argv) != "replay") {
    const std::string tools = saegt::paths::tools_executable();
    ::execv(tools.c_str(), argv);
    saegt::log::report_error("saegt: internal error: cannot run the saegt tools " + tools + " (" +
                             std::strerror(errno) + ")");
    return saegt::service_cli::exit_code::kInternal;
  }
  CLI::App app;
  saegt::service_cli::LogOption log_option;
  saegt::cli::configure_app(app, log_option);
  saegt::cli::ReplayArgs replay_args;
  saegt::cli::add_replay_command(app, replay_args);
  if (const auto code = saegt::service_cli::parse(app, argc, argv, "saegt")) return *code;
  return saegt::cli::guarded([&] {
    log_option.start("saegt");
    return saegt::cli::run_replay_command(replay_args);
  });
}
