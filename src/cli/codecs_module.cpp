// libewa_imgcodecs.so: OpenCV's imgcodecs behind three C entry points the tool finds with
// dlsym (image_io.cpp). Debian's imgcodecs brings ~120 libraries (GDAL, GDCM, codecs); in a
// module opened RTLD_LOCAL their symbols stay out of the global scope, which PoCL's and
// LLVM's lookups search first when the first OpenCL call loads them (~15 ms less start-up),
// and a run that reads no image (--help, --version, a video) does not load them at all.
#include <opencv2/imgcodecs.hpp>
#include <vector>

extern "C" {

// cv::imread(path, IMREAD_UNCHANGED) into *out; 0 when it failed or threw.
int ewa_codecs_read(const char* path, cv::Mat* out) {
    try {
        *out = cv::imread(path, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
        out->release();
    }
    return out->empty() ? 0 : 1;
}

// cv::imwrite(path, *img, params[0..count)); 0 when it failed or threw.
int ewa_codecs_write(const char* path, const cv::Mat* img, const int* params, int count) {
    try {
        return cv::imwrite(path, *img, std::vector<int>(params, params + count)) ? 1 : 0;
    } catch (const cv::Exception&) {
        return 0;
    }
}

// cv::haveImageWriter(path).
int ewa_codecs_have_writer(const char* path) {
    try {
        return cv::haveImageWriter(path) ? 1 : 0;
    } catch (const cv::Exception&) {
        return 0;
    }
}

}  // extern "C"
