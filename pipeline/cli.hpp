// The `talus` command line (run, validate, report, bench), kept apart from
// main.cpp so tests and other front ends can call it. Exit codes: 0 success,
// 2 bad input (config, data, arguments), 1 internal failure.
#pragma once

namespace talus::pipeline {

int run_command_line(int argc, char** argv);

}  // namespace talus::pipeline
