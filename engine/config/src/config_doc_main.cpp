// tfsi-config-doc: writes the generated config reference (docs/config.md).
//   tfsi-config-doc            print to stdout
//   tfsi-config-doc FILE       write FILE
//   tfsi-config-doc --check FILE   exit 1 if FILE differs from the generated text
#include "tfsi/config/run_config.hpp"

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

int main(int argc, char** argv) {
  const std::string text = tfsi::config::config_reference_markdown();
  if (argc == 1) {
    std::cout << text;
    return 0;
  }
  const std::string first = argv[1];
  if (first == "--check" && argc == 3) {
    std::ifstream in(argv[2], std::ios::binary);
    std::ostringstream have;
    have << in.rdbuf();
    if (!in || have.str() != text) {
      std::cerr << argv[2] << " is out of date with the schema; regenerate it with: " << argv[0] << " " << argv[2]
                << "\n";
      return 1;
    }
    return 0;
  }
  if (argc == 2 && first.rfind("--", 0) != 0) {
    std::ofstream out(first, std::ios::binary);
    out << text;
    if (!out) {
      std::cerr << "cannot write " << first << "\n";
      return 1;
    }
    return 0;
  }
  std::cerr << "usage: " << argv[0] << " [--check] [FILE]\n";
  return 2;
}
