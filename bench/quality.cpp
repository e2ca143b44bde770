// Quality benchmark (DESIGN.md section 7): scores warps against a supersampled, box-filtered
// ground truth. For each output pixel the truth is the mean of the bilinearly reconstructed
// source over the pixel's 1x1 footprint, estimated with stratified jittered samples whose
// count per pixel follows the local Jacobian (about kSamplesPerTexel per source texel along
// each axis, capped); convergence is checked by doubling the rate.
//
// usage: ewa_quality [--out DIR] [--sweep] [--no-magick] [--scene NAME]
//   --out DIR    also write every method's image and the truth as PNGs
//   --sweep      score max_anisotropy in {4 ... 16} for ewa, and with EWA_SWEEP_SIGMAS=1
//                also a grid of (sigma_h, sigma_r, cutoff): how the defaults were chosen
//   --no-magick  skip ImageMagick even when `convert` is installed
//   --scene NAME only the scenes whose name contains NAME
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "ewa/ewa.hpp"
#include "scenes.hpp"

namespace {

constexpr double kSamplesPerTexel = 3.0;  // truth: samples per source texel, per axis
constexpr int kMaxSamplesPerAxis = 48;    // cap per pixel and axis (2304 samples)
constexpr double kFarFieldScale = 3.0;    // far field: largest singular value of K >= this

struct Scene {
    std::string name;
    cv::Mat src;    // CV_8UC3 or CV_8UC1
    cv::Matx33d N;  // destination -> source
    cv::Size dsize;
    int border;
    cv::Scalar border_value;
};

std::vector<Scene> makeScenes() {
    std::vector<Scene> scenes;
    cv::Size dsize(320, 240);
    scenes.push_back({"checker_horizon", ewa_scenes::checkerboard(256, 16),
                      ewa_scenes::groundPlane(dsize, 30.0, 220.0, 48.0), dsize, cv::BORDER_WRAP,
                      cv::Scalar(235, 206, 135)});
    // The same plane with the horizon 4 rows above the view: every pixel sees the plane, so
    // ImageMagick (which aborts when the horizon is in view) can render it too.
    scenes.push_back({"checker_near_horizon", ewa_scenes::checkerboard(256, 16),
                      ewa_scenes::groundPlane(dsize, -4.0, 220.0, 48.0), dsize, cv::BORDER_WRAP,
                      cv::Scalar(235, 206, 135)});
    // A page seen at an angle: its far edge is strongly minified.
    cv::Mat page = ewa_scenes::textPage(cv::Size(600, 800));
    std::vector<cv::Point2f> from = {{0, 0}, {599, 0}, {599, 799}, {0, 799}};
    std::vector<cv::Point2f> to = {{110, 20}, {210, 20}, {300, 230}, {20, 230}};
    cv::Matx33d Mpage = cv::getPerspectiveTransform(from, to);
    scenes.push_back(
        {"text_tilted", page, Mpage.inv(), dsize, cv::BORDER_CONSTANT, cv::Scalar(128)});
    // A photograph shrunk 0.3x and rotated 20 degrees.
    cv::Mat photo = ewa_scenes::photo(cv::Size(900, 700));
    cv::Matx23d A = cv::getRotationMatrix2D(cv::Point2f(449.5f, 349.5f), 20.0, 0.3);
    cv::Matx33d Mphoto(A(0, 0), A(0, 1), A(0, 2) - 449.5 + 159.5, A(1, 0), A(1, 1),
                       A(1, 2) - 349.5 + 119.5, 0, 0, 1);
    scenes.push_back(
        {"photo_shrink_rotate", photo, Mphoto.inv(), dsize, cv::BORDER_REFLECT_101, cv::Scalar()});
    // A 2-texel checkerboard shrunk 0.1x and turned 10 degrees: ~100 texels per pixel, the
    // moire case for point sampling; forward and backward EWA must both reach the mean grey.
    cv::Mat fine = ewa_scenes::checkerboard(2200, 2);
    cv::Matx23d B = cv::getRotationMatrix2D(cv::Point2f(1099.5f, 1099.5f), 10.0, 0.1);
    cv::Matx33d Mfine(B(0, 0), B(0, 1), B(0, 2) - 1099.5 + 159.5, B(1, 0), B(1, 1),
                      B(1, 2) - 1099.5 + 119.5, 0, 0, 1);
    scenes.push_back(
        {"checker_shrink0.1", fine, Mfine.inv(), dsize, cv::BORDER_CONSTANT, cv::Scalar(128)});
    // A small photograph magnified 4x: reconstruction, where a forward splat must leave no
    // holes between its samples.
    cv::Mat small = ewa_scenes::photo(cv::Size(80, 60));
    cv::Matx33d Mmag(4, 0, 1.5, 0, 4, 1.5, 0, 0, 1);  // texel centres at pixel 4u + 1.5
    scenes.push_back(
        {"photo_magnify4", small, Mmag.inv(), dsize, cv::BORDER_REFLECT_101, cv::Scalar()});
    return scenes;
}

int borderIndex(int i, int n, int border) {
    return cv::borderInterpolate(i, n,
                                 border == cv::BORDER_TRANSPARENT ? cv::BORDER_CONSTANT : border);
}

// Bilinear reconstruction of src (as doubles) with the border mode; false beyond nothing.
void bilinear(const cv::Mat& src, double u, double v, int border, const cv::Scalar& bv,
              double* out) {
    int cn = src.channels();
    int i0 = static_cast<int>(std::floor(u)), j0 = static_cast<int>(std::floor(v));
    double fu = u - i0, fv = v - j0;
    for (int c = 0; c < cn; ++c) out[c] = 0;
    for (int dj = 0; dj < 2; ++dj) {
        int j = borderIndex(j0 + dj, src.rows, border);
        for (int di = 0; di < 2; ++di) {
            int i = borderIndex(i0 + di, src.cols, border);
            double w = (di ? fu : 1 - fu) * (dj ? fv : 1 - fv);
            for (int c = 0; c < cn; ++c) {
                double f = (i < 0 || j < 0) ? bv[c] : src.ptr<uchar>(j)[i * cn + c];
                out[c] += w * f;
            }
        }
    }
}

// Largest singular value of K = du/dx at (x, y), and whether (x, y) is visible.
double jacobianScale(const cv::Matx33d& N, double x, double y, bool* visible) {
    double p2 = N(2, 0) * x + N(2, 1) * y + N(2, 2);
    *visible = p2 > 1e-12;
    if (!*visible) return 0;
    double u = (N(0, 0) * x + N(0, 1) * y + N(0, 2)) / p2;
    double v = (N(1, 0) * x + N(1, 1) * y + N(1, 2)) / p2;
    double a = (N(0, 0) - u * N(2, 0)) / p2, b = (N(0, 1) - u * N(2, 1)) / p2;
    double c = (N(1, 0) - v * N(2, 0)) / p2, d = (N(1, 1) - v * N(2, 1)) / p2;
    double s1 = a * a + b * b + c * c + d * d, det = a * d - b * c;
    return std::sqrt(0.5 * (s1 + std::sqrt(std::max(s1 * s1 - 4 * det * det, 0.0))));
}

// Truth at `rate` samples per texel; also the scoring mask (footprint fully visible) and the
// far-field mask.
cv::Mat groundTruth(const Scene& s, double rate, cv::Mat* valid, cv::Mat* far) {
    int cn = s.src.channels();
    cv::Mat truth(s.dsize, CV_64FC(cn));
    valid->create(s.dsize, CV_8U);
    far->create(s.dsize, CV_8U);
    cv::parallel_for_(cv::Range(0, s.dsize.height), [&](const cv::Range& rows) {
        std::vector<double> acc(cn), f(cn);
        for (int y = rows.start; y < rows.end; ++y) {
            // Seeded by the row and the rate: the truth does not depend on how parallel_for_
            // splits the rows among its threads, and the check at twice the rate draws other
            // jitter.
            cv::RNG rng(1234 + y + 1000003ull * static_cast<uint64_t>(rate * 16));
            for (int x = 0; x < s.dsize.width; ++x) {
                bool vis_corners = true;
                double scale = 0;
                for (int k = 0; k < 4; ++k) {
                    bool vis;
                    scale = std::max(scale, jacobianScale(s.N, x + (k & 1 ? 0.5 : -0.5),
                                                          y + (k & 2 ? 0.5 : -0.5), &vis));
                    vis_corners = vis_corners && vis;
                }
                valid->at<uchar>(y, x) = vis_corners;
                far->at<uchar>(y, x) = vis_corners && scale >= kFarFieldScale;
                double* t = truth.ptr<double>(y) + x * cn;
                if (!vis_corners) {
                    for (int c = 0; c < cn; ++c) t[c] = s.border_value[c];
                    continue;
                }
                int n = std::min(kMaxSamplesPerAxis,
                                 std::max(4, static_cast<int>(std::ceil(rate * scale))));
                std::fill(acc.begin(), acc.end(), 0.0);
                for (int sj = 0; sj < n; ++sj) {
                    for (int si = 0; si < n; ++si) {
                        double px = x - 0.5 + (si + rng.uniform(0.0, 1.0)) / n;
                        double py = y - 0.5 + (sj + rng.uniform(0.0, 1.0)) / n;
                        cv::Vec3d p = s.N * cv::Vec3d(px, py, 1);
                        bilinear(s.src, p[0] / p[2], p[1] / p[2], s.border, s.border_value,
                                 f.data());
                        for (int c = 0; c < cn; ++c) acc[c] += f[c];
                    }
                }
                for (int c = 0; c < cn; ++c) t[c] = acc[c] / (n * n);
            }
        }
    });
    return truth;
}

double psnr(const cv::Mat& img, const cv::Mat& truth, const cv::Mat& mask) {
    cv::Mat a;
    img.convertTo(a, CV_64F);
    cv::Mat d = a - truth;
    d = d.mul(d);
    cv::Scalar sum = cv::sum(d.reshape(1, d.rows).reshape(d.channels()));
    double total = 0;
    int cn = img.channels();
    cv::Mat dm = d.reshape(1, d.rows * d.cols);  // one row per pixel
    cv::Mat m = mask.reshape(1, mask.rows * mask.cols);
    double count = 0;
    for (int i = 0; i < dm.rows; ++i) {
        if (!m.at<uchar>(i)) continue;
        for (int c = 0; c < cn; ++c) total += dm.at<double>(i, c);
        count += cn;
    }
    (void)sum;
    if (count == 0) return 0;
    double mse = total / count;
    return 10 * std::log10(255.0 * 255.0 / std::max(mse, 1e-12));
}

bool haveMagick() { return std::system("convert -version > /dev/null 2>&1") == 0; }

// ImageMagick's -distort Perspective with four correspondences taken from N, in its
// coordinates (pixel centres at +0.5). Returns an empty Mat on failure.
cv::Mat runMagick(const Scene& s, const std::string& filter, const std::string& dir,
                  double* seconds) {
    std::string in = dir + "/magick_in_" + s.name + ".png";
    std::string out =
        dir + "/magick_out_" + s.name + "_" + (filter.empty() ? "default" : filter) + ".png";
    cv::imwrite(in, s.src);
    std::string points;
    const double xs[4][2] = {{0.1, 0.2}, {0.9, 0.2}, {0.9, 0.95}, {0.1, 0.95}};
    for (const auto& p : xs) {
        double x = p[0] * (s.dsize.width - 1), y = p[1] * (s.dsize.height - 1);
        cv::Vec3d q = s.N * cv::Vec3d(x, y, 1);
        points += cv::format("%.6f,%.6f %.6f,%.6f  ", q[0] / q[2] + 0.5, q[1] / q[2] + 0.5, x + 0.5,
                             y + 0.5);
    }
    const char* vp = s.border == cv::BORDER_WRAP        ? "tile"
                     : s.border == cv::BORDER_CONSTANT  ? "background"
                     : s.border == cv::BORDER_REPLICATE ? "edge"
                                                        : "mirror";
    std::string bg =
        s.src.channels() == 1
            ? cv::format("gray(%d)", static_cast<int>(s.border_value[0]))
            : cv::format("rgb(%d,%d,%d)", static_cast<int>(s.border_value[2]),
                         static_cast<int>(s.border_value[1]), static_cast<int>(s.border_value[0]));
    std::string cmd =
        "convert '" + in + "' -background '" + bg + "' -virtual-pixel " + vp +
        (filter.empty() ? "" : " -filter " + filter) +
        cv::format(" -define distort:viewport=%dx%d+0+0", s.dsize.width, s.dsize.height) +
        " -distort Perspective '" + points + "' '" + out + "'";
    auto t0 = std::chrono::steady_clock::now();
    int rc = std::system(cmd.c_str());
    *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rc != 0) return cv::Mat();
    cv::Mat img = cv::imread(out, s.src.channels() == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    return img.size() == s.dsize ? img : cv::Mat();
}

// Pixels whose centre maps at least kInsideMargin texels inside the source's extent: where a
// forward splat (which covers only the source) and a gather (which also shows the border
// mode's extension) are both defined.
constexpr double kInsideMargin = 1.0;
cv::Mat insideSource(const Scene& s) {
    cv::Mat mask(s.dsize, CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < s.dsize.height; ++y) {
        for (int x = 0; x < s.dsize.width; ++x) {
            cv::Vec3d p = s.N * cv::Vec3d(x, y, 1);
            if (!(p[2] > 0)) continue;
            double u = p[0] / p[2], v = p[1] / p[2], m = kInsideMargin - 0.5;
            if (u >= m && v >= m && u <= s.src.cols - 1 - m && v <= s.src.rows - 1 - m) {
                mask.at<uchar>(y, x) = 255;
            }
        }
    }
    return mask;
}

// The forward splat of the same warp. Meaningless on a WRAP plane (the source tiles an
// infinite plane; a splat throws only the source's own samples and a ring), so not run there.
cv::Mat runSplat(const Scene& s) {
    cv::Mat dst;
    ewa::splatPerspective(s.src, dst, s.N, s.dsize, cv::WARP_INVERSE_MAP, s.border, s.border_value);
    return dst;
}

cv::Mat runEwa(const Scene& s, const ewa::Params& p) {
    cv::Mat dst;
    ewa::warpPerspective(s.src, dst, s.N, s.dsize, cv::WARP_INVERSE_MAP, s.border, s.border_value,
                         p);
    return dst;
}

}  // namespace

int main(int argc, char** argv) {
    std::string out_dir;
    std::string only;  // --scene: names containing it
    bool sweep = false, magick = true, exact_paths = true;
    int repeat = 1;  // --repeat: timed runs per method (the median is reported)
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--out" && i + 1 < argc) {
            out_dir = argv[++i];
        } else if (a == "--sweep") {
            sweep = true;
        } else if (a == "--no-magick") {
            magick = false;
        } else if (a == "--scene" && i + 1 < argc) {
            only = argv[++i];
        } else if (a == "--no-exact") {
            exact_paths = false;
        } else if (a == "--repeat" && i + 1 < argc) {
            repeat = std::max(1, std::atoi(argv[++i]));
        } else {
            std::fprintf(stderr,
                         "usage: ewa_quality [--out DIR] [--sweep] [--no-magick] [--scene NAME] "
                         "[--no-exact] [--repeat N]\n");
            return 2;
        }
    }
    if (!std::getenv("POCL_CACHE_DIR")) setenv("POCL_CACHE_DIR", "pocl_cache", 0);
    std::string tmp_dir = out_dir.empty()
                              ? std::filesystem::temp_directory_path().string() + "/ewa_quality"
                              : out_dir;
    std::filesystem::create_directories(tmp_dir);
    magick = magick && haveMagick();
    std::printf("device: %s\n", ewa::Context::instance().deviceName().c_str());
    std::printf(
        "PSNR in dB against the box-filtered truth (all = every fully visible pixel, "
        "far = where the warp minifies >= %.0fx)\n\n",
        kFarFieldScale);
    std::printf("%-20s %-34s %8s %8s %8s %9s\n", "scene", "method", "all", "far", "inside",
                "time_ms");
    for (const Scene& s : makeScenes()) {
        if (!only.empty() && s.name.find(only) == std::string::npos) continue;
        cv::Mat valid, far, valid2, far2;
        cv::Mat truth = groundTruth(s, kSamplesPerTexel, &valid, &far);
        cv::Mat truth2 = groundTruth(s, 2 * kSamplesPerTexel, &valid2, &far2);
        cv::Mat inside = valid & insideSource(s);
        std::printf("%-20s %-34s %8.2f %8.2f %8.2f %9s\n", s.name.c_str(),
                    "(truth vs truth at 2x rate)", psnr(truth, truth2, valid),
                    psnr(truth, truth2, far), psnr(truth, truth2, inside), "");
        auto report = [&](const std::string& method, const cv::Mat& img, double ms) {
            std::printf("%-20s %-34s %8.2f %8.2f %8.2f %9.1f\n", s.name.c_str(), method.c_str(),
                        psnr(img, truth, valid), psnr(img, truth, far), psnr(img, truth, inside),
                        ms);
            if (!out_dir.empty()) cv::imwrite(out_dir + "/" + s.name + "_" + method + ".png", img);
        };
        // The median of `repeat` timed runs, after an untimed warm-up (kernel build).
        auto timed = [repeat](auto fn, cv::Mat* img) {
            *img = fn();
            std::vector<double> ms;
            for (int r = 0; r < repeat; ++r) {
                auto t0 = std::chrono::steady_clock::now();
                *img = fn();
                ms.push_back(
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count());
            }
            std::sort(ms.begin(), ms.end());
            return ms[ms.size() / 2];
        };
        cv::Mat img;
        double gauss_ms = timed([&] { return runEwa(s, ewa::Params()); }, &img);
        report("ewa", img, gauss_ms);
        ewa::Params exact;
        exact.pyramid = false;
        double ms = 0;
        if (exact_paths) {
            ms = timed([&] { return runEwa(s, exact); }, &img);
            report("ewa_exact(no pyramid)", img, ms);
        }
        for (auto [filter, name] : {std::pair(ewa::Filter::Robidoux, "robidoux"),
                                    std::pair(ewa::Filter::Lanczos, "lanczos")}) {
            ewa::Params p;
            p.filter = filter;
            ms = timed([&] { return runEwa(s, p); }, &img);
            report(std::string("ewa_") + name, img, ms);
            std::printf("%-20s %-34s %35.2f\n", s.name.c_str(),
                        (std::string("time ") + name + " / Gaussian").c_str(), ms / gauss_ms);
            p.pyramid = false;
            if (!exact_paths) continue;
            try {
                ms = timed([&] { return runEwa(s, p); }, &img);
                report(std::string("ewa_") + name + "_exact", img, ms);
            } catch (const cv::Exception&) {  // past the exact filter's cost limit
                std::printf("%-20s %-34s %35s\n", s.name.c_str(),
                            (std::string("ewa_") + name + "_exact").c_str(),
                            "refused (exact-filter cost limit)");
            }
        }
        if (s.border != cv::BORDER_WRAP) {
            ms = timed([&] { return runSplat(s); }, &img);
            report("ewa_splat(forward)", img, ms);
        }
        ms = timed(
            [&] {
                cv::Mat d;
                cv::warpPerspective(s.src, d, s.N, s.dsize, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                                    s.border, s.border_value);
                return d;
            },
            &img);
        report("cv_INTER_LINEAR", img, ms);
        if (magick) {
            for (std::string filter : {"", "Gaussian"}) {
                double sec = 0;
                cv::Mat m = runMagick(s, filter, tmp_dir, &sec);
                std::string name = "magick_" + (filter.empty() ? "default(Robidoux)" : filter);
                if (m.empty()) {
                    std::printf("%-20s %-34s   failed\n", s.name.c_str(), name.c_str());
                } else {
                    report(name, m, sec * 1000);
                }
            }
        }
        if (!out_dir.empty()) {
            cv::Mat t8;
            truth.convertTo(t8, CV_8U);
            cv::imwrite(out_dir + "/" + s.name + "_truth.png", t8);
        }
        if (sweep) {
            for (double A : {4.0, 6.0, 8.0, 9.0, 10.0, 12.0, 16.0}) {
                ewa::Params p;
                p.max_anisotropy = A;
                cv::Mat e = runEwa(s, p);
                std::printf("sweep_aniso %-20s max_anisotropy=%-4.0f %8.2f %8.2f\n", s.name.c_str(),
                            A, psnr(e, truth, valid), psnr(e, truth, far));
            }
        }
        if (sweep && std::getenv("EWA_SWEEP_SIGMAS")) {
            for (double sh : {0.2, 0.25, 0.3, 0.35, 0.4, 0.5}) {
                for (double sr : {0.4, 0.45, 0.5, 0.55, 0.6}) {
                    for (double r : {2.0, 2.25, 2.5, 2.75, 3.0}) {
                        ewa::Params p;
                        p.sigma_h = sh;
                        p.sigma_r = sr;
                        p.cutoff = r;
                        cv::Mat e = runEwa(s, p);
                        std::printf(
                            "sweep %-20s sigma_h=%.2f sigma_r=%.2f cutoff=%.1f %8.2f %8.2f\n",
                            s.name.c_str(), sh, sr, r, psnr(e, truth, valid), psnr(e, truth, far));
                    }
                }
            }
        }
    }
    return 0;
}
