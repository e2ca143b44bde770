// numpy arrays and cv::Mat, as cv2 lays them out: HxW (one channel) or HxWxC, rows of pixels
// of interleaved channels.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <opencv2/core.hpp>

namespace ewa_python {

namespace nb = nanobind;

// The depths an argument may have: images (uint8, uint16, float32), maps (float32), matrices
// (float32, float64).
enum class Depths { Image, Map, Matrix };

// A cv::Mat reading `obj` (a numpy array or anything numpy.asarray takes): a view of its memory
// when its rows hold whole pixels of consecutive channels (C-contiguous arrays, row slices),
// else a contiguous copy (column slices, negative strides, Fortran order). Throws cv::Exception
// naming `name` when obj is not an array of 2 or 3 dimensions with an accepted dtype. The view
// lives as long as `obj`.
cv::Mat matFromArray(nb::handle obj, const char* name, Depths depths);

// A cv::Mat writing into `obj`, a writable array that must have exactly `shape` (H, W, C; a
// one-channel destination may also be HxW) and `depth`, with whole pixels per row. Throws
// cv::Exception naming `name` otherwise.
cv::Mat matIntoArray(nb::handle obj, const char* name, cv::Size size, int type);

// A numpy array owning `mat` (no copy): HxW for one channel, else HxWxC.
nb::object arrayFromMat(cv::Mat mat);

// numpy's name of an OpenCV depth ("uint8", ...).
const char* dtypeName(int depth);

}  // namespace ewa_python
