// OpenCV's image codecs, or its video codecs, in a helper process, for two reasons
// (docs/design.md, section 6):
// - A small image's run loads them beside OpenCL instead of after it. The dynamic loader loads
//   one library at a time per process: in one process the codecs' ~140 libraries (~120 ms
//   here) wait for PoCL's and LLVM's. A process forked at the start loads them at the same
//   time, decodes the inputs and encodes the outputs; the tool sends it paths and pixels over
//   a socket.
// - A decoder or encoder that crashes on a hostile file ends a worker process of the helper,
//   not the tool: that file fails with a message, and a batch goes on with the next. A video
//   fails at the frame, with its partial output removed.
#pragma once

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace ewa_cli {

// OpenCV's imgcodecs behind libewa_imgcodecs.so's three entry points (codecs_module.cpp).
struct Codecs {
    int (*read)(const char*, cv::Mat*) = nullptr;
    int (*write)(const char*, const cv::Mat*, const int*, int) = nullptr;
    int (*have_writer)(const char*) = nullptr;
};

// A codec call the helper could not answer: the decoder or encoder crashed on that file, or
// the helper has ended. what() says which, without the path (the caller names the file).
struct CodecsCrashed : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Opens the module in this process (openModule) and fills *c: returns "" when it did, else
// what the tool says of it (moduleProblem).
std::string openCodecs(Codecs* c);

// Lets startCodecsHelper fork: only ewa-warp's main() calls it, so a program that runs the
// tool's functions in-process (a fuzz target, a test) never forks.
void allowCodecsHelper();

// Forks the helper, which starts loading libewa_imgcodecs.so at once; from then on the image
// functions (image_io.hpp) run their codecs there. Call it before the run's first image is
// read or written. Does nothing (the codecs then load in this process at their first use)
// unless allowed, when this process has a second thread (fork copies only the caller's), or
// when the fork fails. The helper is a supervisor that forks a worker, which loads the
// codecs, and a fresh one each time a worker dies on a request or is killed because the
// request took longer than timeout_s seconds (> 0; 0: no limit; a decoder that hangs on a
// file): the call then throws CodecsCrashed saying so. helpers = 2 (a batch) forks a second
// helper, which does the encoding, so that the batch's reader and writer threads decode and
// encode at once.
// which = Video: the workers load libewa_videoio.so instead, and serve the helperVideo*
// calls (a video run: the first helper decodes the input, the second encodes the output).
enum class HelperCodecs { Images, Video };
void startCodecsHelper(int helpers = 1, double timeout_s = 0,
                       HelperCodecs which = HelperCodecs::Images);

// Ends the helper, if one runs, and reaps it (no process outlives the tool): ewa-warp's
// main() calls it before exiting, when every output is in place.
void finishCodecsHelper();

// The helper's side of the codecs' three calls (codecs_module.cpp's signatures): used by
// image_io.cpp when startCodecsHelper forked one. Each throws CodecsCrashed when the decoder
// or encoder crashed on that file or outlasted the time limit (the next call goes to a fresh
// worker) or the helper has gone, UsageError when the module did not open there.
int helperRead(const char* path, cv::Mat* out);
int helperWrite(const char* path, const cv::Mat* img, const int* params, int count);
int helperHaveWriter(const char* path);

// The video helpers' side of video_io.hpp: open the input (its facts, videoFacts, or empty
// when it does not open) and read its next frame (false at its end); open the output, write
// a frame and close it (false when the encoder failed). Each throws CodecsCrashed as the
// image calls do; a worker that dies takes its open video with it, so the run ends there.
cv::Mat helperVideoOpenReader(const char* path);
bool helperVideoRead(cv::Mat* frame);
bool helperVideoOpenWriter(const char* path, int fourcc, double fps, cv::Size size, bool color);
bool helperVideoWrite(const cv::Mat& frame);
bool helperVideoClose();

// Whether the image codecs run in a helper process; whether the video codecs do.
bool codecsInHelper();
bool videoInHelper();

}  // namespace ewa_cli
