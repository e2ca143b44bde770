// cv::Exception -> ewa.error and its subclasses (errors.hpp).
#include "errors.hpp"

#include <opencv2/core.hpp>

namespace ewa_python {

namespace nb = nanobind;

namespace {

// ewa.error's subclasses, by what went wrong; owned references, kept for the process.
PyObject* g_argument_error = nullptr;
PyObject* g_format_error = nullptr;
PyObject* g_device_error = nullptr;

// The class for an OpenCV error code: bad values and sizes are ArgumentError, unsupported
// types FormatError, OpenCL and the rest DeviceError.
PyObject* classOf(int code) {
    switch (code) {
        case cv::Error::StsBadArg:
        case cv::Error::StsBadSize:
        case cv::Error::StsOutOfRange:
        case cv::Error::StsBadFlag:
        case cv::Error::StsUnmatchedSizes:
        case cv::Error::StsNoMem:
            return g_argument_error;
        case cv::Error::StsUnsupportedFormat:
            return g_format_error;
        default:
            return g_device_error;
    }
}

}  // namespace

void bindErrors(nb::module_& m) {
    m.def(
        "_set_error_classes",
        [](nb::handle error, nb::handle argument, nb::handle format, nb::handle device) {
            for (nb::handle cls : {argument, format, device}) {
                if (!PyType_Check(cls.ptr()) || !PyObject_IsSubclass(cls.ptr(), error.ptr())) {
                    throw nb::type_error("ewa: error classes must derive from ewa.error");
                }
            }
            g_argument_error = argument.inc_ref().ptr();
            g_format_error = format.inc_ref().ptr();
            g_device_error = device.inc_ref().ptr();
        },
        "Called once by ewa/__init__.py with the classes cv::Exception becomes.");
    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const cv::Exception& e) {
            PyObject* cls = classOf(e.code);
            if (!cls) {
                PyErr_SetString(PyExc_RuntimeError, e.err.c_str());
                return;
            }
            nb::object exc = nb::steal(PyObject_CallFunction(cls, "s", e.err.c_str()));
            if (!exc.is_valid()) return;  // the call left its own Python error set
            exc.attr("code") = e.code;
            PyErr_SetObject(cls, exc.ptr());
        }
    });
}

}  // namespace ewa_python
