// cv::Exception -> ewa.error and its subclasses (errors.hpp).
#include "errors.hpp"

#include <opencv2/core.hpp>

namespace ewa_python {

namespace nb = nanobind;

namespace {

PyObject* g_error = nullptr;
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

PyObject* newClass(nb::module_& m, const char* name, PyObject* bases, const char* doc) {
    std::string qualified = std::string("ewa.") + name;
    PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
    if (!cls) throw nb::python_error();
    m.attr(name) = nb::handle(cls);
    return cls;
}

}  // namespace

void bindErrors(nb::module_& m) {
    g_error = newClass(m, "error", PyExc_Exception,
                       "Every error ewa raises. `code` holds OpenCV's error code (cv2.error's "
                       "numbering), the message the library's own.");
    nb::object bases = nb::make_tuple(nb::handle(g_error), nb::handle(PyExc_ValueError));
    g_argument_error = newClass(m, "ArgumentError", bases.ptr(),
                                "A bad argument value or size (also a ValueError).");
    bases = nb::make_tuple(nb::handle(g_error), nb::handle(PyExc_TypeError));
    g_format_error = newClass(m, "FormatError", bases.ptr(),
                              "An unsupported dtype, channel count or argument type (also a "
                              "TypeError).");
    bases = nb::make_tuple(nb::handle(g_error), nb::handle(PyExc_RuntimeError));
    g_device_error = newClass(m, "DeviceError", bases.ptr(),
                              "An OpenCL failure or no OpenCL device (also a RuntimeError).");
    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const cv::Exception& e) {
            PyObject* cls = classOf(e.code);
            nb::object exc = nb::steal(PyObject_CallFunction(cls, "s", e.err.c_str()));
            if (!exc.is_valid()) return;  // the call left its own Python error set
            exc.attr("code") = e.code;
            PyErr_SetObject(cls, exc.ptr());
        }
    });
}

}  // namespace ewa_python
