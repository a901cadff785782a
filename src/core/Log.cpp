#include "lbdem/core/Log.hpp"

#include <cstdio>
#include <iostream>

namespace lbdem::log {
namespace {
int gRank = 0;
bool gQuiet = false;
} // namespace

void setRank(int r) {
    gRank = r;
}
void setQuiet(bool q) {
    gQuiet = q;
}

void info(const std::string& msg) {
    if (gRank == 0 && !gQuiet) std::cout << msg << std::endl;
}
void result(const std::string& msg) {
    if (gRank == 0) std::cout << msg << std::endl;
}
void warn(const std::string& msg) {
    if (gRank == 0) std::cerr << "lbdem: warning: " << msg << std::endl;
}
void error(const std::string& msg) {
    std::cerr << "lbdem: error: " << msg << std::endl;
}

} // namespace lbdem::log
