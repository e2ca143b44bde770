// ewa.Params: every field of ewa::Params (include/ewa/params.hpp), with its default and range.
#include "params.hpp"

#include <nanobind/stl/string.h>

#include <ewa/ewa.hpp>
#include <string>

namespace nb = nanobind;
using namespace nb::literals;

namespace ewa_python {

namespace {

const char* filterName(ewa::Filter f) {
    switch (f) {
        case ewa::Filter::Gaussian:
            return "Gaussian";
        case ewa::Filter::Robidoux:
            return "Robidoux";
        case ewa::Filter::Lanczos:
            return "Lanczos";
    }
    return "?";
}

std::string repr(const ewa::Params& p) {
    return cv::format(
        "ewa.Params(sigma_r=%g, sigma_h=%g, cutoff=%g, pyramid=%s, max_anisotropy=%g, "
        "min_coverage=%g, max_footprint=%g, device_memory_budget=%zu, filter=Filter.%s, "
        "anti_ringing=%s, alpha=Alpha.%s, linear_light=%s, backend=Backend.%s)",
        p.sigma_r, p.sigma_h, p.cutoff, p.pyramid ? "True" : "False", p.max_anisotropy,
        p.min_coverage, p.max_footprint, p.device_memory_budget, filterName(p.filter),
        p.anti_ringing ? "True" : "False",
        p.alpha == ewa::Alpha::Independent ? "Independent" : "Premultiplied",
        p.linear_light ? "True" : "False",
        p.backend == ewa::Backend::OpenCL ? "OpenCL" : "Reference");
}

}  // namespace

void bindParams(nb::module_& m) {
    nb::enum_<ewa::Filter>(m, "Filter", "The gather's filter (Params.filter).")
        .value("Gaussian", ewa::Filter::Gaussian,
               "Default: smooth, no ringing; the splat's only filter.")
        .value("Robidoux", ewa::Filter::Robidoux,
               "ImageMagick's default EWA filter (Keys cubic): sharper, small negative lobe.")
        .value("Lanczos", ewa::Filter::Lanczos,
               "Jinc-windowed Jinc, 3 lobes (ImageMagick's EWA Lanczos): sharpest.");
    nb::enum_<ewa::Alpha>(m, "Alpha", "How 4-channel images treat alpha (Params.alpha).")
        .value("Independent", ewa::Alpha::Independent,
               "Every channel filtered alone, as OpenCV does (default).")
        .value("Premultiplied", ewa::Alpha::Premultiplied,
               "Colour weighted by alpha: no dark fringe at transparent edges.");
    nb::enum_<ewa::Backend>(m, "Backend", "Which implementation runs a call (Params.backend).")
        .value("OpenCL", ewa::Backend::OpenCL, "The OpenCL kernels (default).")
        .value("Reference", ewa::Backend::Reference,
               "The C++ double-precision reference: slow, for debugging and tests.");

    const ewa::Params d;
    nb::class_<ewa::Params>(m, "Params",
                            "The filter's settings. Every field is a keyword of the "
                            "constructor; values are checked when a call uses them "
                            "(ArgumentError names the field).")
        .def(
            "__init__",
            [](ewa::Params* p, double sigma_r, double sigma_h, double cutoff, bool pyramid,
               double max_anisotropy, double min_coverage, double max_footprint,
               size_t device_memory_budget, ewa::Filter filter, bool anti_ringing, ewa::Alpha alpha,
               bool linear_light, ewa::Backend backend) {
                new (p) ewa::Params();
                p->sigma_r = sigma_r;
                p->sigma_h = sigma_h;
                p->cutoff = cutoff;
                p->pyramid = pyramid;
                p->max_anisotropy = max_anisotropy;
                p->min_coverage = min_coverage;
                p->max_footprint = max_footprint;
                p->device_memory_budget = device_memory_budget;
                p->filter = filter;
                p->anti_ringing = anti_ringing;
                p->alpha = alpha;
                p->linear_light = linear_light;
                p->backend = backend;
            },
            nb::kw_only(), "sigma_r"_a = d.sigma_r, "sigma_h"_a = d.sigma_h, "cutoff"_a = d.cutoff,
            "pyramid"_a = d.pyramid, "max_anisotropy"_a = d.max_anisotropy,
            "min_coverage"_a = d.min_coverage, "max_footprint"_a = d.max_footprint,
            "device_memory_budget"_a = d.device_memory_budget, "filter"_a = d.filter,
            "anti_ringing"_a = d.anti_ringing, "alpha"_a = d.alpha,
            "linear_light"_a = d.linear_light, "backend"_a = d.backend)
        .def_rw("sigma_r", &ewa::Params::sigma_r,
                "Reconstruction kernel R = sigma_r^2 I, source texels. Default 0.55, in "
                "[1e-3, 1e3]. Larger blurs magnified output, smaller shows the texel grid.")
        .def_rw("sigma_h", &ewa::Params::sigma_h,
                "Anti-alias prefilter H = sigma_h^2 I, destination pixels. Default 0.4, in "
                "[1e-3, 1e3]. Larger is softer and aliases less.")
        .def_rw("cutoff", &ewa::Params::cutoff,
                "Mahalanobis cut-off of the Gaussian; cost grows as its square. Default 2, in "
                "[0.5, 8].")
        .def_rw("pyramid", &ewa::Params::pyramid,
                "Gaussian pyramid with anisotropy clamp: bounded cost at any minification. "
                "Default True; False is the exact filter (calls past 4e9 texel visits are "
                "refused). Gather only.")
        .def_rw("max_anisotropy", &ewa::Params::max_anisotropy,
                "Largest ratio of the ellipse's axes before the minor one is raised (pyramid "
                "only). Default 9, in [1, 64].")
        .def_rw("min_coverage", &ewa::Params::min_coverage,
                "Splat only: pixels whose coverage is below this get borderValue. Default "
                "0.5, in [1e-6, 1].")
        .def_rw("max_footprint", &ewa::Params::max_footprint,
                "Splat only: largest footprint side, destination pixels; wider footprints are "
                "skipped. Default 128, >= 1.")
        .def_rw("device_memory_budget", &ewa::Params::device_memory_budget,
                "Device memory one call may use, bytes; 0 (default): the device's own size. "
                "The destination is produced in bands that fit; calls whose inputs do not fit "
                "are refused.")
        .def_rw("filter", &ewa::Params::filter,
                "Gather only: Filter.Gaussian (default), Filter.Robidoux or Filter.Lanczos.")
        .def_rw("anti_ringing", &ewa::Params::anti_ringing,
                "Robidoux and Lanczos: clamp each channel to the range of the texels under the "
                "positive core (no halos). Default True.")
        .def_rw("alpha", &ewa::Params::alpha,
                "Gather only, 4 channels: Alpha.Independent (default) or Alpha.Premultiplied.")
        .def_rw("linear_light", &ewa::Params::linear_light,
                "Gather only, 8/16-bit: filter in linear light (sRGB decoded, then encoded). "
                "Default False; float images are refused with it.")
        .def_rw("backend", &ewa::Params::backend,
                "Backend.OpenCL (default) or Backend.Reference (the C++ double-precision "
                "reference).")
        .def("__repr__", &repr)
        // Pickling (dask ships Params to its workers): every field, in the constructor's order.
        .def("__getstate__",
             [](const ewa::Params& p) {
                 return nb::make_tuple(p.sigma_r, p.sigma_h, p.cutoff, p.pyramid, p.max_anisotropy,
                                       p.min_coverage, p.max_footprint, p.device_memory_budget,
                                       p.filter, p.anti_ringing, p.alpha, p.linear_light,
                                       p.backend);
             })
        .def("__setstate__", [](ewa::Params& p, nb::tuple t) {
            if (nb::len(t) != 13) throw nb::value_error("ewa: a Params state has 13 fields");
            new (&p) ewa::Params();
            p.sigma_r = nb::cast<double>(t[0]);
            p.sigma_h = nb::cast<double>(t[1]);
            p.cutoff = nb::cast<double>(t[2]);
            p.pyramid = nb::cast<bool>(t[3]);
            p.max_anisotropy = nb::cast<double>(t[4]);
            p.min_coverage = nb::cast<double>(t[5]);
            p.max_footprint = nb::cast<double>(t[6]);
            p.device_memory_budget = nb::cast<size_t>(t[7]);
            p.filter = nb::cast<ewa::Filter>(t[8]);
            p.anti_ringing = nb::cast<bool>(t[9]);
            p.alpha = nb::cast<ewa::Alpha>(t[10]);
            p.linear_light = nb::cast<bool>(t[11]);
            p.backend = nb::cast<ewa::Backend>(t[12]);
        });
}

void bindConstants(nb::module_& m) {
    m.attr("BORDER_CONSTANT") = static_cast<int>(cv::BORDER_CONSTANT);
    m.attr("BORDER_REPLICATE") = static_cast<int>(cv::BORDER_REPLICATE);
    m.attr("BORDER_REFLECT") = static_cast<int>(cv::BORDER_REFLECT);
    m.attr("BORDER_WRAP") = static_cast<int>(cv::BORDER_WRAP);
    m.attr("BORDER_REFLECT_101") = static_cast<int>(cv::BORDER_REFLECT_101);
    m.attr("BORDER_TRANSPARENT") = static_cast<int>(cv::BORDER_TRANSPARENT);
    m.attr("WARP_INVERSE_MAP") = static_cast<int>(cv::WARP_INVERSE_MAP);
    m.attr("INTER_LINEAR") = static_cast<int>(cv::INTER_LINEAR);
    m.attr("INTER_CUBIC") = static_cast<int>(cv::INTER_CUBIC);
    m.attr("INTER_AREA") = static_cast<int>(cv::INTER_AREA);
    m.attr("RANSAC") = static_cast<int>(cv::RANSAC);
    m.attr("LMEDS") = static_cast<int>(cv::LMEDS);
    m.attr("RHO") = static_cast<int>(cv::RHO);
    m.attr("USAC_MAGSAC") = static_cast<int>(cv::USAC_MAGSAC);
}

}  // namespace ewa_python
