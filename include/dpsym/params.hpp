// Parameter structs declare each field once, in a static `fields` table:
//
//   struct AxesParams {
//       int radius = 1;
//       StageBorder border = StageBorder::FollowSymmetry;
//
//       template <class Self, class Visit>
//       static void fields(Self& s, Visit&& v) {
//           v(s.radius, "radius", accept::atLeast(1), "q >= 1: the neighbourhood |x' - x| <= q");
//           v(s.border, "border", detail::kStageBorderNames, "clip, wrap, or the DPS border");
//       }
//       void validate() const { validateFields(*this); }
//       void read(const cv::FileNode& fn) { readFields(*this, fn); }
//       void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
//   };
//
// One line per field gives its file key, the values it accepts and its
// meaning; validate(), read() and write() follow from the table, and so do
// the Python class's keywords, properties, repr, equality, pickling and stub
// (pyx/dpsym/glue/py_params.hpp walks the same table). A field is
//   v(member, name, accepts, doc)    numbers (double, int), points, sizes, matrices
//   v(member, name, names, doc)      an enum, written by name (a {value, "name"} table)
//   v(member, name, doc)             a bool, a cv::Mat, a nested struct with its own
//                                    table (a node), a std::optional of one, or any
//                                    type with read/write/validate (a node)
// `name` is the Python name and the file key, or fieldName("centre", "u0",
// "v0") where they differ (a point or size has a key per component).
//
// Files: saveParams(path, p) / loadParams(path, p) put the struct under its
// node (kNodeName, e.g. "symmetry"; null for a struct whose fields are all
// nodes) with a type and format tag at the root (kTypeName), and refuse a file
// written for something else (detail/storage.hpp).
//
// The tables' machinery is detail/fields.hpp; the files', detail/storage.hpp.
#ifndef DPSYM_PARAMS_HPP
#define DPSYM_PARAMS_HPP

#include "detail/fields.hpp"   // Accepts, accept::, FieldName, validateFields, readFields, writeFields, ...
#include "detail/storage.hpp"  // saveParams, loadParams

#endif
