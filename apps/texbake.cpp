// The texbake executable: src/cli/main.cpp is all of it.

#include "cli/cli.h"

int main(int argc, char** argv) { return texbake::cli::main(argc, argv); }
