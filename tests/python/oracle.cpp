// The C++ side of the Python tests and the Python overhead benchmark: runs one ewa call on
// inputs read from an OpenCV FileStorage file and writes its results to another, so pytest can
// check that the Python module gives the C++ library's bits for the same inputs.
//
// usage: ewa_py_oracle IN.yml OUT.yml [REPEAT]
//   IN holds `op` (warpPerspective, remap, splatPerspective, splat, fitHomography), the
//   arrays (src, M, map1 and map2: remap's maps or the splat's map_x and map_y, dst: the
//   initial destination, for TRANSPARENT,
//   src_points, dst_points; value: 1x4), the numbers (dsize_w, dsize_h, flags, border,
//   interpolation; method: an ewa::Estimator, threshold, min_inliers) and any ewa::Params
//   field by name (enums as their index). OUT gets dst and coverage, or
//   H, mask, rms and max; with REPEAT, the op runs that many more times and OUT also gets
//   `ms`, each run's wall time.
#include <chrono>
#include <ewa/ewa.hpp>
#include <iostream>
#include <string>

namespace {

// A number the Python side wrote (cv2.FileStorage writes every number as a real).
double number(const cv::FileNode& root, const char* name, double fallback = 0) {
    return root[name].empty() ? fallback : static_cast<double>(root[name]);
}
int integer(const cv::FileNode& root, const char* name) {
    return static_cast<int>(number(root, name));
}

ewa::Params readParams(const cv::FileNode& root) {
    ewa::Params p;
    auto num = [&](const char* name, double& field) { field = number(root, name, field); };
    auto flag = [&](const char* name, bool& field) { field = number(root, name, field) != 0; };
    num("sigma_r", p.sigma_r);
    num("sigma_h", p.sigma_h);
    num("cutoff", p.cutoff);
    flag("pyramid", p.pyramid);
    num("max_anisotropy", p.max_anisotropy);
    num("min_coverage", p.min_coverage);
    num("max_footprint", p.max_footprint);
    flag("anti_ringing", p.anti_ringing);
    flag("linear_light", p.linear_light);
    p.filter = static_cast<ewa::Filter>(integer(root, "filter"));
    p.alpha = static_cast<ewa::Alpha>(integer(root, "alpha"));
    p.backend = static_cast<ewa::Backend>(integer(root, "backend"));
    return p;
}

std::vector<cv::Point2d> readPoints(const cv::FileNode& node) {
    cv::Mat m;
    node >> m;  // N x 2, CV_64F
    std::vector<cv::Point2d> pts;
    for (int i = 0; i < m.rows; ++i) pts.emplace_back(m.at<double>(i, 0), m.at<double>(i, 1));
    return pts;
}

int run(const std::string& in_path, const std::string& out_path, int repeat) {
    cv::FileStorage in(in_path, cv::FileStorage::READ);
    if (!in.isOpened()) {
        std::cerr << "ewa_py_oracle: cannot read " << in_path << "\n";
        return 1;
    }
    const cv::FileNode root = in.root();
    const std::string op = root["op"];
    cv::Mat src, M, map1, map2, dst, coverage;
    root["src"] >> src;
    root["M"] >> M;
    root["map1"] >> map1;
    root["map2"] >> map2;
    if (!root["dst"].empty()) root["dst"] >> dst;
    const cv::Size dsize(integer(root, "dsize_w"), integer(root, "dsize_h"));
    const int flags = integer(root, "flags"), border = integer(root, "border");
    cv::Mat value_m;  // 1x4 CV_64F
    root["value"] >> value_m;
    cv::Scalar value;
    for (int i = 0; i < static_cast<int>(value_m.total()) && i < 4; ++i) {
        value[i] = value_m.at<double>(i);
    }
    const ewa::Params params = readParams(root);
    const cv::Mat dst_init = dst.clone();

    ewa::HomographyFit fit;
    auto once = [&] {
        dst = dst_init.clone();
        if (op == "warpPerspective") {
            ewa::warpPerspective(src, dst, M, dsize, flags, border, value, params);
        } else if (op == "remap") {
            ewa::remap(src, dst, map1, map2, integer(root, "interpolation"), border, value, params);
        } else if (op == "splatPerspective") {
            ewa::splatPerspective(src, dst, M, dsize, flags, border, value, params, coverage);
        } else if (op == "splat") {
            ewa::splat(src, dst, map1, map2, dsize, value, params, coverage);
        } else if (op == "fitHomography") {
            ewa::HomographyOptions options;
            options.estimator = static_cast<ewa::Estimator>(integer(root, "method"));
            options.ransac_threshold = number(root, "threshold");
            options.min_inlier_fraction = number(root, "min_inliers");
            fit = ewa::fitHomography(readPoints(root["src_points"]), readPoints(root["dst_points"]),
                                     options);
        } else {
            throw std::runtime_error("unknown op " + op);
        }
    };
    once();
    cv::FileStorage out(out_path, cv::FileStorage::WRITE | cv::FileStorage::BASE64);
    if (op == "fitHomography") {
        out << "H" << cv::Mat(fit.H) << "mask" << cv::Mat(fit.inliers, true) << "rms"
            << fit.rms_error << "max" << fit.max_error;
    }
    if (!dst.empty()) out << "dst" << dst;
    if (!coverage.empty()) out << "coverage" << coverage;
    if (repeat > 0) {
        std::vector<double> ms;
        for (int i = 0; i < repeat; ++i) {
            auto t0 = std::chrono::steady_clock::now();
            once();
            ms.push_back(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count());
        }
        out << "ms" << ms;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::cerr << "usage: ewa_py_oracle IN.yml OUT.yml [REPEAT]\n";
        return 2;
    }
    try {
        return run(argv[1], argv[2], argc > 3 ? std::stoi(argv[3]) : 0);
    } catch (const std::exception& e) {
        std::cerr << "ewa_py_oracle: " << e.what() << "\n";
        return 1;
    }
}
