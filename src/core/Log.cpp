#include "lbdem/core/Log.hpp"

#include <cstdio>
#include <iostream>
#include <ostream>

namespace lbdem::log {
namespace {
int gRank = 0;
bool gQuiet = false;
std::ostream* gCopy = nullptr;
void copy(const std::string& line) {
    if (gCopy && gRank == 0) *gCopy << line << std::endl;
}
} // namespace

void copyTo(std::ostream* out) {
    gCopy = out;
}

void setRank(int r) {
    gRank = r;
}
void setQuiet(bool q) {
    gQuiet = q;
}

void info(const std::string& msg) {
    if (gRank == 0 && !gQuiet) std::cout << msg << std::endl;
    copy(msg);
}
void result(const std::string& msg) {
    if (gRank == 0) std::cout << msg << std::endl;
    copy(msg);
}
void warn(const std::string& msg) {
    if (gRank == 0) std::cerr << "lbdem: warning: " << msg << std::endl;
    copy("lbdem: warning: " + msg);
}
void error(const std::string& msg) {
    std::cerr << "lbdem: error: " << msg << std::endl;
    copy("lbdem: error: " + msg);
}

} // namespace lbdem::log
