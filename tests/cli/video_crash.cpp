// A video decoder and encoder that crash or hang: preloaded into ewa-warp by video_test. From
// its fifth call on, FFmpeg's avcodec_send_packet (what OpenCV's decoder calls per packet)
// aborts the process that decodes when EWA_TEST_VIDEO_DECODER is "crash", or never returns
// when it is "hang"; avcodec_send_frame (the encoder's call per frame) the same under
// EWA_TEST_VIDEO_ENCODER. Otherwise both call FFmpeg's own, found in the libavcodec that
// OpenCV's videoio loaded (not in the global scope: the tool dlopens its video module).
#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace {

constexpr int kFirstFailingCall = 5;

void failAt(const char* variable, int call) {
    const char* how = std::getenv(variable);
    if (!how || call < kFirstFailingCall) return;
    if (std::strcmp(how, "hang") == 0) {
        for (;;) ::pause();
    }
    std::abort();
}

void* ffmpegFunction(const char* name) {
    void* avcodec = ::dlopen("libavcodec.so.59", RTLD_LAZY | RTLD_NOLOAD);
    return avcodec ? ::dlsym(avcodec, name) : nullptr;
}

using Send = int (*)(void*, const void*);

}  // namespace

extern "C" int avcodec_send_packet(void* codec, const void* packet) {
    static int calls = 0;
    failAt("EWA_TEST_VIDEO_DECODER", ++calls);
    static const auto own = reinterpret_cast<Send>(ffmpegFunction("avcodec_send_packet"));
    return own(codec, packet);
}

extern "C" int avcodec_send_frame(void* codec, const void* frame) {
    static int calls = 0;
    failAt("EWA_TEST_VIDEO_ENCODER", ++calls);
    static const auto own = reinterpret_cast<Send>(ffmpegFunction("avcodec_send_frame"));
    return own(codec, frame);
}
