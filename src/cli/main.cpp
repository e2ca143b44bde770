// ewa-warp: warp an image by a homography (given, or fitted to point pairs) with EWA.
#include <string>
#include <vector>

#include "tool.hpp"

int main(int argc, char** argv) {
    return ewa_cli::runTool(std::vector<std::string>(argv + 1, argv + argc));
}
