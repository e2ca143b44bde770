// ewa-warp: warp an image by a homography (given, or fitted to point pairs) with EWA.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "codecs_helper.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
    ewa_cli::allowCodecsHelper();  // this process may fork one (codecs_helper.hpp)
    const int rc = ewa_cli::runTool(std::vector<std::string>(argv + 1, argv + argc));
    // Every output is complete and renamed into place by now: the process ends without tearing
    // down the ~150 shared libraries' static state (OpenCV's codecs, PoCL's device threads).
    ewa_cli::finishCodecsHelper();
    std::fflush(nullptr);
    std::_Exit(rc);
}
