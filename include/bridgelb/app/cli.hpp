#pragma once
// The `bridgelb` command line (CLI11): run, check, validate, bench.
// Exit codes: 0 ok, 1 run or validation failed, 2 bad input.
namespace bridgelb::app {
int main(int argc, char** argv);
}
