// The codecs' helper process (codecs_helper.hpp).
#include "codecs_helper.hpp"

#include <dirent.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <vector>

#include "modules.hpp"
#include "options.hpp"

namespace ewa_cli {

namespace {

enum Op : int32_t { kRead = 1, kWrite = 2, kHaveWriter = 3 };

// A request: then the path, `count` ints of parameters and (a write) `bytes` of pixels.
struct Request {
    int32_t op, path_len, count, rows, cols, type;
    int64_t bytes;
};
// A reply: ok (1, 0, or -1: the module did not open, `bytes` of message follow), then (a read
// that worked) `bytes` of pixels.
struct Reply {
    int32_t ok, rows, cols, type;
    int64_t bytes;
};

bool g_allowed = false;
int g_fd = -1;  // the tool's end of the socket, once the helper runs
pid_t g_pid = -1;
std::mutex g_mutex;

bool readAll(int fd, void* data, size_t n) {
    auto* p = static_cast<char*>(data);
    while (n > 0) {
        ssize_t got = ::read(fd, p, n);
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) return false;
        p += got;
        n -= static_cast<size_t>(got);
    }
    return true;
}

bool writeAll(int fd, const void* data, size_t n) {
    const auto* p = static_cast<const char*>(data);
    while (n > 0) {
        ssize_t put = ::send(fd, p, n, MSG_NOSIGNAL);
        if (put < 0 && errno == EINTR) continue;
        if (put <= 0) return false;
        p += put;
        n -= static_cast<size_t>(put);
    }
    return true;
}

// This process's threads: fork copies only the calling one.
int threadCount() {
    DIR* dir = ::opendir("/proc/self/task");
    if (!dir) return -1;
    int n = 0;
    while (const dirent* e = ::readdir(dir)) n += e->d_name[0] != '.';
    ::closedir(dir);
    return n;
}

// The helper: opens the module (its libraries' load is the point), then serves requests until
// the tool's end closes (the tool exited), and ends without running any destructor.
[[noreturn]] void serve(int fd) {
    Codecs codecs;
    const std::string problem = openCodecs(&codecs);
    for (;;) {
        Request q;
        if (!readAll(fd, &q, sizeof(q)) || q.path_len < 0 || q.count < 0 || q.bytes < 0) break;
        std::string path(static_cast<size_t>(q.path_len), '\0');
        std::vector<int> params(static_cast<size_t>(q.count));
        cv::Mat img;
        if (!readAll(fd, path.data(), path.size()) ||
            !readAll(fd, params.data(), params.size() * sizeof(int))) {
            break;
        }
        if (q.op == kWrite) {
            img.create(q.rows, q.cols, q.type);
            if (static_cast<int64_t>(img.total() * img.elemSize()) != q.bytes ||
                !readAll(fd, img.data, static_cast<size_t>(q.bytes))) {
                break;
            }
        }
        Reply r{};
        if (!problem.empty()) {
            r.ok = -1;
            r.bytes = static_cast<int64_t>(problem.size());
            if (!writeAll(fd, &r, sizeof(r)) || !writeAll(fd, problem.data(), problem.size()))
                break;
            continue;
        }
        if (q.op == kRead) {
            cv::Mat m;
            r.ok = codecs.read(path.c_str(), &m);
            if (r.ok && !m.isContinuous()) m = m.clone();
            if (r.ok) {
                r.rows = m.rows;
                r.cols = m.cols;
                r.type = m.type();
                r.bytes = static_cast<int64_t>(m.total() * m.elemSize());
            }
            if (!writeAll(fd, &r, sizeof(r)) ||
                (r.ok && !writeAll(fd, m.data, static_cast<size_t>(r.bytes)))) {
                break;
            }
            continue;
        }
        r.ok = q.op == kWrite ? codecs.write(path.c_str(), &img, params.data(), q.count)
                              : codecs.have_writer(path.c_str());
        if (!writeAll(fd, &r, sizeof(r))) break;
    }
    std::_Exit(0);
}

// One request and its reply; the pixels of a read into *out. Throws UsageError when the
// helper has gone, or with the module's problem when it did not open there.
int call(int32_t op, const char* path, const int* params, int count, const cv::Mat* img,
         cv::Mat* out) {
    std::lock_guard<std::mutex> lock(g_mutex);
    const std::string p(path);
    cv::Mat pixels;
    if (img) pixels = img->isContinuous() ? *img : img->clone();
    Request q{op,
              static_cast<int32_t>(p.size()),
              count,
              pixels.rows,
              pixels.cols,
              img ? pixels.type() : 0,
              static_cast<int64_t>(pixels.total() * pixels.elemSize())};
    Reply r{};
    bool ok = writeAll(g_fd, &q, sizeof(q)) && writeAll(g_fd, p.data(), p.size()) &&
              writeAll(g_fd, params, static_cast<size_t>(count) * sizeof(int)) &&
              (!img || writeAll(g_fd, pixels.data, static_cast<size_t>(q.bytes))) &&
              readAll(g_fd, &r, sizeof(r));
    if (ok && r.ok < 0) {
        std::string problem(static_cast<size_t>(std::max<int64_t>(r.bytes, 0)), '\0');
        if (readAll(g_fd, problem.data(), problem.size())) throw UsageError(problem);
        ok = false;
    }
    if (ok && op == kRead && r.ok) {
        out->create(r.rows, r.cols, r.type);
        ok = static_cast<int64_t>(out->total() * out->elemSize()) == r.bytes &&
             readAll(g_fd, out->data, static_cast<size_t>(r.bytes));
    }
    if (!ok) {
        throw UsageError(std::string(op == kRead ? "cannot read image '" : "cannot write '") +
                         path + "': the image codecs' helper process ended (its decoder or " +
                         "encoder crashed)");
    }
    return r.ok;
}

}  // namespace

std::string openCodecs(Codecs* c) {
    std::string error;
    if (void* handle = openModule("libewa_imgcodecs.so", &error)) {
        c->read = reinterpret_cast<decltype(c->read)>(::dlsym(handle, "ewa_codecs_read"));
        c->write = reinterpret_cast<decltype(c->write)>(::dlsym(handle, "ewa_codecs_write"));
        c->have_writer =
            reinterpret_cast<decltype(c->have_writer)>(::dlsym(handle, "ewa_codecs_have_writer"));
        if (c->read && c->write && c->have_writer) return "";
        error = "its entry points are missing";
    }
    return moduleProblem("image support", "libewa_imgcodecs.so", error);
}

void allowCodecsHelper() { g_allowed = true; }

bool codecsInHelper() { return g_fd >= 0; }

void startCodecsHelper() {
    if (!g_allowed || g_fd >= 0 || threadCount() != 1) return;
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) return;
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(sv[0]);
        ::close(sv[1]);
        return;
    }
    if (pid == 0) {
        // The helper ends with the tool: when its socket closes, or (killed) by this signal.
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) std::_Exit(0);
        // Only its socket stays open: the tool's standard streams and files are not held
        // (a pipe from the tool ends when the tool does), and the decoders' own warnings go
        // nowhere (the tool reports what failed).
        const int sock = ::fcntl(sv[1], F_DUPFD, 3);  // above the standard streams
        const int null = ::open("/dev/null", O_RDWR);
        for (int fd = 0; fd <= 2; ++fd) ::dup2(null, fd);
        ::dup2(sock, 3);
        ::close_range(4, ~0U, 0);
        serve(3);
    }
    ::close(sv[1]);
    g_fd = sv[0];
    g_pid = pid;
}

void finishCodecsHelper() {
    if (g_fd < 0) return;
    std::lock_guard<std::mutex> lock(g_mutex);
    // Every request has had its reply (each waits for it), so the helper holds no work: it
    // is killed rather than left to finish loading the codecs after an early error.
    ::kill(g_pid, SIGKILL);
    while (::waitpid(g_pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    ::close(g_fd);
    g_fd = -1;
}

int helperRead(const char* path, cv::Mat* out) {
    return call(kRead, path, nullptr, 0, nullptr, out);
}

int helperWrite(const char* path, const cv::Mat* img, const int* params, int count) {
    return call(kWrite, path, params, count, img, nullptr);
}

int helperHaveWriter(const char* path) {
    return call(kHaveWriter, path, nullptr, 0, nullptr, nullptr);
}

}  // namespace ewa_cli
