// The codecs' helper process (codecs_helper.hpp).
#include "codecs_helper.hpp"

#include <dirent.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <mutex>
#include <new>
#include <vector>

#include "modules.hpp"
#include "options.hpp"
#include "video_io.hpp"

namespace ewa_cli {

namespace {

// An image helper's three calls, and a video helper's five: open a video and read its next
// frame (the decoder's helper), open an output video, write a frame and close it (the
// encoder's). A video helper's worker keeps its one open video from request to request.
enum Op : int32_t {
    kRead = 1,
    kWrite = 2,
    kHaveWriter = 3,
    kVideoOpenRead = 4,
    kVideoRead = 5,
    kVideoOpenWrite = 6,
    kVideoWrite = 7,
    kVideoClose = 8,
};

// Whether op goes to the encoding helper when a second one runs.
bool encodes(int32_t op) { return op == kWrite || op >= kVideoOpenWrite; }

// Reply::ok besides the codec call's own result.
constexpr int32_t kModuleProblem = -1;  // the module did not open: `bytes` of message follow
constexpr int32_t kCrashed = -2;        // the worker died on the request: `rows` holds the signal
constexpr int32_t kTimedOut = -3;  // the request outlasted the time limit: `rows` holds it, in ms

// A request: then the path, `count` ints of parameters and `bytes` of pixels (an image or a
// frame to write; a video's frame rate, as one double, to open it for writing).
struct Request {
    int64_t seq;  // 1, 2, ...: the reply carries it back
    int32_t op, path_len, count, rows, cols, type;
    int64_t bytes;
};
// A reply: ok (the call's result, kModuleProblem, kCrashed or kTimedOut), then (a read that
// worked) `bytes` of pixels: the image or the frame, or an opened video's facts (videoFacts).
struct Reply {
    int64_t seq;
    int32_t ok, rows, cols, type;
    int64_t bytes;
};

// The tool's side of one helper (a supervisor and its worker).
struct Channel {
    int fd = -1;  // the tool's end of the socket once the helper runs; -2 once it has ended
    pid_t pid = -1;
    int64_t seq = 0;
    std::mutex mutex;  // one request at a time
};
// One helper, or (a batch) two: the second encodes while the first decodes, as a batch's
// writer and reader threads ask.
Channel g_channels[2];
bool g_allowed = false;
HelperCodecs g_codecs = HelperCodecs::Images;  // what the running helpers' workers load

// How often a supervisor with a time limit looks at its worker's request.
constexpr long kWatchNs = 20'000'000;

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

// The request a worker is on, in memory the supervisor shares: its seq from when the request
// is read whole until its reply is sent, -seq while the reply is being sent, 0 in between;
// kKilled once the supervisor has claimed the request to kill the worker for it. The worker
// and the supervisor each swap the seq away (compare-exchange), so exactly one of them
// answers a request that outlasts the limit just as its reply is ready: the worker, which
// then sends its reply whole, or the supervisor, whose worker then sends nothing.
using InFlight = std::atomic<int64_t>;
constexpr int64_t kKilled = INT64_MAX;

// A worker: opens the module (its libraries' load is the point) and serves requests until
// the tool's end closes (the tool exited), and ends without running any destructor.
[[noreturn]] void serve(int fd, InFlight* in_flight) {
    Codecs codecs;
    VideoModule video;
    const std::string problem =
        g_codecs == HelperCodecs::Video ? openVideoModule(&video) : openCodecs(&codecs);
    std::unique_ptr<VideoReader> reader;  // a video helper's open input or output
    std::unique_ptr<VideoWriter> writer;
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
        if (q.bytes > 0) {
            img.create(q.rows, q.cols, q.type);
            if (static_cast<int64_t>(img.total() * img.elemSize()) != q.bytes ||
                !readAll(fd, img.data, static_cast<size_t>(q.bytes))) {
                break;
            }
        }
        in_flight->store(q.seq);
        Reply r{};
        r.seq = q.seq;
        cv::Mat m;
        if (!problem.empty()) {
            r.ok = kModuleProblem;
            r.bytes = static_cast<int64_t>(problem.size());
        } else {
            switch (q.op) {
                case kRead:
                    r.ok = codecs.read(path.c_str(), &m);
                    break;
                case kWrite:
                    r.ok = codecs.write(path.c_str(), &img, params.data(), q.count);
                    break;
                case kHaveWriter:
                    r.ok = codecs.have_writer(path.c_str());
                    break;
                case kVideoOpenRead:
                    reader.reset(video.open_reader(path.c_str()));
                    r.ok = reader != nullptr;
                    if (reader) m = videoFacts(*reader);
                    break;
                case kVideoRead:
                    r.ok = reader && reader->read(m);
                    break;
                case kVideoOpenWrite:
                    writer.reset(params.size() == 4 && img.total() == 1 && img.type() == CV_64F
                                     ? video.open_writer(path.c_str(), params[0], img.at<double>(0),
                                                         params[1], params[2], params[3] != 0)
                                     : nullptr);
                    r.ok = writer != nullptr;
                    break;
                case kVideoWrite:
                    r.ok = writer != nullptr;
                    if (writer) writer->write(img);
                    break;
                case kVideoClose:
                    r.ok = writer && writer->close();
                    writer.reset();
                    break;
                default:
                    break;
            }
            if (r.ok > 0 && !m.empty()) {
                if (!m.isContinuous()) m = m.clone();
                r.rows = m.rows;
                r.cols = m.cols;
                r.type = m.type();
                r.bytes = static_cast<int64_t>(m.total() * m.elemSize());
            }
        }
        int64_t own = q.seq;
        if (!in_flight->compare_exchange_strong(own, -q.seq)) {
            for (;;) ::pause();  // claimed by the supervisor, which is killing this worker
        }
        const bool sent =
            writeAll(fd, &r, sizeof(r)) &&
            (r.ok != kModuleProblem || writeAll(fd, problem.data(), problem.size())) &&
            (r.ok <= 0 || r.bytes == 0 || writeAll(fd, m.data, static_cast<size_t>(r.bytes)));
        in_flight->store(0);
        if (!sent) break;
    }
    std::_Exit(0);
}

// Waits for the worker to end and returns its status. With a time limit (limit_ms > 0) it
// looks at the worker's request every kWatchNs: one in flight for longer than the limit gets
// the worker killed (unless it has started its reply), and *timed_out its seq.
int awaitWorker(pid_t worker, InFlight* in_flight, int limit_ms, int64_t* timed_out) {
    int64_t watched = 0;
    timespec since{};
    for (;;) {
        int status = 0;
        const pid_t w = ::waitpid(worker, &status, limit_ms > 0 ? WNOHANG : 0);
        if (w == worker) return status;
        if (w < 0 && errno != EINTR) std::_Exit(0);
        if (w != 0) continue;
        timespec now{};
        ::clock_gettime(CLOCK_MONOTONIC, &now);
        const int64_t seq = in_flight->load();
        if (seq != watched) {
            watched = seq;
            since = now;
        } else if (seq > 0 && seq != kKilled && *timed_out == 0 &&
                   (now.tv_sec - since.tv_sec) * 1000 + (now.tv_nsec - since.tv_nsec) / 1000000 >=
                       limit_ms) {
            int64_t claimed = seq;
            if (in_flight->compare_exchange_strong(claimed, kKilled)) {
                *timed_out = seq;
                ::kill(worker, SIGKILL);
            }
        }
        const timespec pause{0, kWatchNs};
        ::nanosleep(&pause, nullptr);
    }
}

// The helper: a supervisor that forks a worker, which opens the module and serves the
// requests (serve). A worker that dies on a request (a decoder or encoder crashed on a file),
// or that the supervisor kills because the request outlasted limit_ms (> 0; a decoder that
// hangs), is answered for (kCrashed, kTimedOut) and replaced by a fresh one, which opens the
// module again: the failure costs that request, not the run. The supervisor never opens the
// module (a worker forked from it after would fault its pages in again, ~20 ms of a small
// image's run). Ends when a worker ends on its own.
[[noreturn]] void supervise(int fd, int limit_ms) {
    void* shared = ::mmap(nullptr, sizeof(InFlight), PROT_READ | PROT_WRITE,
                          MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    auto* in_flight = shared == MAP_FAILED ? nullptr : new (shared) InFlight(0);
    const pid_t self = ::getpid();
    for (;;) {
        const pid_t worker = in_flight ? ::fork() : -1;
        if (worker <= 0) {  // the worker, or (no fork, no shared word) this process, alone
            if (worker == 0) {
                ::prctl(PR_SET_PDEATHSIG, SIGKILL);
                if (::getppid() != self) std::_Exit(0);
                const rlimit no_core{0, 0};  // a crash on a hostile file leaves no core behind
                ::setrlimit(RLIMIT_CORE, &no_core);
            }
            InFlight own{0};
            serve(fd, in_flight ? in_flight : &own);
        }
        int64_t timed_out = 0;
        const int status = awaitWorker(worker, in_flight, limit_ms, &timed_out);
        if (!WIFSIGNALED(status)) std::_Exit(0);  // the tool's end closed
        const int64_t word = in_flight->exchange(0);
        // Died while sending its reply: the stream holds part of it, and only the tool's
        // seeing the helper end keeps the two sides in step.
        if (word < 0) std::_Exit(0);
        if (word > 0) {
            const bool killed = word == kKilled;
            Reply r{};
            r.seq = killed ? timed_out : word;
            r.ok = killed ? kTimedOut : kCrashed;
            r.rows = killed ? limit_ms : WTERMSIG(status);
            if (!writeAll(fd, &r, sizeof(r))) std::_Exit(0);
        }
    }
}

// One request to channel c and its reply; the pixels of a read into *out. Throws
// CodecsCrashed when the decoder or encoder crashed on it or the helper has gone, UsageError
// with the module's problem when it did not open there. The caller holds c.mutex.
int request(Channel& c, int32_t op, const char* path, const int* params, int count,
            const cv::Mat* img, cv::Mat* out) {
    const bool video = g_codecs == HelperCodecs::Video;
    const std::string media = video ? "video" : "image";
    const std::string role = encodes(op) ? "encoder" : "decoder";
    const std::string codec = "the " + media + " " + role;
    const char* on_it = video ? "" : " on it";  // a video's caller names the frame
    if (c.fd < 0) {
        throw CodecsCrashed("the " + media + " codecs' helper process ended on an earlier " +
                            (video ? "frame" : "file"));
    }
    const std::string p(path);
    cv::Mat pixels;
    if (img) pixels = img->isContinuous() ? *img : img->clone();
    Request q{++c.seq,
              op,
              static_cast<int32_t>(p.size()),
              count,
              pixels.rows,
              pixels.cols,
              img ? pixels.type() : 0,
              static_cast<int64_t>(pixels.total() * pixels.elemSize())};
    Reply r{};
    bool ok = writeAll(c.fd, &q, sizeof(q)) && writeAll(c.fd, p.data(), p.size()) &&
              writeAll(c.fd, params, static_cast<size_t>(count) * sizeof(int)) &&
              (!img || writeAll(c.fd, pixels.data, static_cast<size_t>(q.bytes))) &&
              readAll(c.fd, &r, sizeof(r)) && r.seq == q.seq;
    if (ok && r.ok == kCrashed) {
        const char* name = ::strsignal(r.rows);
        throw CodecsCrashed(codec + " crashed" + on_it + " (signal " + std::to_string(r.rows) +
                            (name ? std::string(", ") + name : "") + ")");
    }
    if (ok && r.ok == kTimedOut) {
        throw CodecsCrashed(codec + " did not finish" + on_it + " within " +
                            cv::format("%g", r.rows / 1000.0) + " s (--codec-timeout)");
    }
    if (ok && r.ok == kModuleProblem) {
        std::string problem(static_cast<size_t>(std::max<int64_t>(r.bytes, 0)), '\0');
        if (readAll(c.fd, problem.data(), problem.size())) throw UsageError(problem);
        ok = false;
    }
    if (ok && out && r.ok > 0 && r.bytes > 0) {
        out->create(r.rows, r.cols, r.type);
        ok = static_cast<int64_t>(out->total() * out->elemSize()) == r.bytes &&
             readAll(c.fd, out->data, static_cast<size_t>(r.bytes));
    }
    if (!ok) {
        ::close(c.fd);
        c.fd = -2;  // later requests say so at once
        throw CodecsCrashed("the " + media + " codecs' helper process ended (its " + role +
                            " crashed)");
    }
    return r.ok;
}

// A request to its helper: a write to the second when it runs, everything else to the first.
int call(int32_t op, const char* path, const int* params, int count, const cv::Mat* img,
         cv::Mat* out) {
    Channel& c = encodes(op) && g_channels[1].fd != -1 ? g_channels[1] : g_channels[0];
    std::lock_guard<std::mutex> lock(c.mutex);
    return request(c, op, path, params, count, img, out);
}

// Forks one helper (startCodecsHelper) into c; false when it could not.
bool startChannel(Channel& c, int limit_ms) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) return false;
    // Pixels cross in large writes: a few context switches per image, not one per 200 KB.
    for (int fd : sv) {
        const int bytes = 4 << 20;
        ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof(bytes));
        ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof(bytes));
    }
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(sv[0]);
        ::close(sv[1]);
        return false;
    }
    if (pid == 0) {
        // The helper ends with the tool: when its socket closes, or (killed) by this signal.
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) std::_Exit(0);
        ::setpgid(0, 0);  // a group of its own and its workers', which the tool ends together
        // Only its socket stays open: the tool's standard streams and files (the other
        // helper's socket among them) are not held (a pipe from the tool ends when the tool
        // does), and the decoders' own warnings go nowhere (the tool reports what failed).
        const int sock = ::fcntl(sv[1], F_DUPFD, 3);  // above the standard streams
        const int null = ::open("/dev/null", O_RDWR);
        for (int fd = 0; fd <= 2; ++fd) ::dup2(null, fd);
        ::dup2(sock, 3);
        ::close_range(4, ~0U, 0);
        supervise(3, limit_ms);
    }
    ::setpgid(pid, pid);  // also here: the group exists before the tool may end it
    ::close(sv[1]);
    c.fd = sv[0];
    c.pid = pid;
    return true;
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

// The first helper's socket is -1 until it runs and again once it is finished (-2 when it
// ended early: its calls then say so).
bool codecsInHelper() { return g_channels[0].fd != -1 && g_codecs == HelperCodecs::Images; }

bool videoInHelper() { return g_channels[0].fd != -1 && g_codecs == HelperCodecs::Video; }

void startCodecsHelper(int helpers, double timeout_s, HelperCodecs which) {
    if (!g_allowed || codecsInHelper() || threadCount() != 1) return;
    g_codecs = which;
    // A supervisor's worker is reparented to this process when the supervisor dies, so that
    // finishCodecsHelper reaps it too.
    ::prctl(PR_SET_CHILD_SUBREAPER, 1);
    // Milliseconds, at least 1 where there is a limit; beyond 2^31 ms (24 days): none.
    const int limit_ms =
        timeout_s > 0 && timeout_s * 1000 < 2147483647.0 ? std::max(1, int(timeout_s * 1000)) : 0;
    if (startChannel(g_channels[0], limit_ms) && helpers > 1) {
        startChannel(g_channels[1], limit_ms);
    }
}

void finishCodecsHelper() {
    for (Channel& c : g_channels) {
        if (c.pid < 0) continue;
        std::lock_guard<std::mutex> lock(c.mutex);
        // Every request has had its reply (each waits for it), so the helper holds no work:
        // it is killed rather than left to finish loading the codecs after an early error.
        ::kill(-c.pid, SIGKILL);  // the supervisor and its worker
        ::kill(c.pid, SIGKILL);
        while (::waitpid(c.pid, nullptr, 0) < 0 && errno == EINTR) {
        }
        // Its worker, reparented to this process by then.
        for (;;) {
            if (::waitpid(-c.pid, nullptr, 0) > 0) continue;
            if (errno != EINTR) break;
        }
        if (c.fd >= 0) ::close(c.fd);
        c.fd = -1;
        c.pid = -1;
    }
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

cv::Mat helperVideoOpenReader(const char* path) {
    cv::Mat facts;
    return call(kVideoOpenRead, path, nullptr, 0, nullptr, &facts) > 0 ? facts : cv::Mat();
}

bool helperVideoRead(cv::Mat* frame) {
    return call(kVideoRead, "", nullptr, 0, nullptr, frame) > 0 && !frame->empty();
}

bool helperVideoOpenWriter(const char* path, int fourcc, double fps, cv::Size size, bool color) {
    const int params[4] = {fourcc, size.width, size.height, color ? 1 : 0};
    const cv::Mat rate(1, 1, CV_64F, cv::Scalar(fps));
    return call(kVideoOpenWrite, path, params, 4, &rate, nullptr) > 0;
}

bool helperVideoWrite(const cv::Mat& frame) {
    return call(kVideoWrite, "", nullptr, 0, &frame, nullptr) > 0;
}

bool helperVideoClose() { return call(kVideoClose, "", nullptr, 0, nullptr, nullptr) > 0; }

}  // namespace ewa_cli
