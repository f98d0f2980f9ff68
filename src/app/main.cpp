// Placeholder entry point; the command line is built in src/app/cli.cpp.
#include "bridgelb/app/cli.hpp"

int main(int argc, char** argv) { return bridgelb::app::main(argc, argv); }
