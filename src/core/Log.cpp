#include "lbdem/core/Log.hpp"

#include <cstdio>
#include <iostream>
#include <ostream>

namespace lbdem::log {
namespace {
int gRank = 0;
bool gQuiet = false;
std::ostream* gCopy = nullptr;
bool gKeepStdout = false;
std::vector<std::string>* gWarnings = nullptr;
std::ostream& out() {
    return gKeepStdout ? std::cerr : std::cout;
}
void copy(const std::string& line) {
    if (gCopy && gRank == 0) *gCopy << line << std::endl;
}
} // namespace

void copyTo(std::ostream* out) {
    gCopy = out;
}

void keepStdout(std::vector<std::string>* warnings) {
    gKeepStdout = true;
    gWarnings = warnings;
}

void setRank(int r) {
    gRank = r;
}
void setQuiet(bool q) {
    gQuiet = q;
}

void info(const std::string& msg) {
    if (gRank == 0 && !gQuiet) out() << msg << std::endl;
    copy(msg);
}
void result(const std::string& msg) {
    if (gRank == 0) out() << msg << std::endl;
    copy(msg);
}
void warn(const std::string& msg) {
    if (gRank == 0) std::cerr << "lbdem: warning: " << msg << std::endl;
    if (gWarnings && gRank == 0) gWarnings->push_back(msg);
    copy("lbdem: warning: " + msg);
}
void error(const std::string& msg) {
    // every failing rank prints its error (a job ended by MPI_Abort agrees on nothing first): one
    // write of the whole line, so that two ranks' lines never interleave ("lbdem: error: lbdem:
    // error: ..." when std::cerr wrote the prefix and the message apart)
    const std::string line = "lbdem: error: " + msg + "\n";
    std::cerr.flush();
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fflush(stderr);
    copy("lbdem: error: " + msg);
}

} // namespace lbdem::log
