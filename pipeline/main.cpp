// The `talus` executable; everything happens in pipeline/cli.cpp.
#include "pipeline/cli.hpp"

int main(int argc, char** argv) { return talus::pipeline::run_command_line(argc, argv); }
