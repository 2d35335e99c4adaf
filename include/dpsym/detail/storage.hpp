// Parameter files: every opening of a cv::FileStorage and every choice of the
// node a struct lives in, for the C++ programs and the Python binding alike.
//
// A file written by saveParams holds, at its root,
//   dpsym_format: 1                  the layout version
//   dpsym_params: "SymmetryParams"   what was saved
// and the struct under its node (P::kNodeName, e.g. "symmetry"), or, for a
// struct whose fields are themselves nodes (PipelineParams), those nodes at
// the root. loadParams reads P's node wherever a file has it (a pipeline file
// also serves SymmetryParams::load), refuses a tagged file that has nothing
// of P, and reads files written before the tags (no dpsym_format) as before:
// P's node, else the root.
#ifndef DPSYM_DETAIL_STORAGE_HPP
#define DPSYM_DETAIL_STORAGE_HPP

#include <string>

#include <opencv2/core.hpp>

#include "errors.hpp"
#include "../params.hpp"  // FieldName, HasFields (its end includes this file)

namespace dpsym {
namespace detail {

constexpr int kFormatVersion = 1;

inline cv::FileStorage openStorage(const std::string& path, int mode) {
    const bool reading = mode == cv::FileStorage::READ;
    if (path.find('\0') != std::string::npos)
        DPSYM_FAIL(cv::Error::StsBadArg, "path must not contain a NUL byte");
    cv::FileStorage fs;
    try {
        fs.open(path, mode);
    } catch (const cv::Exception& e) {  // a parse error: say which file
        DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: %s", path.c_str(), e.err.c_str());
    }
    if (!fs.isOpened())
        DPSYM_FAIL(cv::Error::StsError, "cannot open %s for %s", path.c_str(), reading ? "reading" : "writing");
    return fs;
}

// Whether a root-level struct (kNodeName null) finds any of its nodes in fn.
template <class P>
bool hasAnyNode(const cv::FileNode& fn) {
    if constexpr (!HasFields<P>::value) {
        return true;  // reads itself: its read() says what it accepts
    } else {
        bool found = false;
        P p;
        P::fields(p, [&](auto&, const auto& name, auto&&...) { found = found || !fn[FieldName(name).key()].empty(); });
        return found;
    }
}

// The node `p` is read from, or an error naming the file.
template <class P>
cv::FileNode paramsNode(const cv::FileStorage& fs, const std::string& path) {
    const cv::FileNode root = fs.root();
    const cv::FileNode format = root["dpsym_format"];
    if (format.empty()) {  // written before format tags: as it was read then
        const cv::FileNode node = P::kNodeName ? root[P::kNodeName] : cv::FileNode();
        return node.empty() ? root : node;
    }
    if (!format.isInt() || static_cast<int>(format) < 1 || static_cast<int>(format) > kFormatVersion)
        DPSYM_FAIL(cv::Error::StsBadArg, "%s has dpsym_format %s: this dpsym reads format 1 to %d", path.c_str(),
                   format.isInt() ? std::to_string(static_cast<int>(format)).c_str() : "(not a number)",
                   kFormatVersion);
    const cv::FileNode saved = root["dpsym_params"];
    const std::string what = saved.isString() ? static_cast<std::string>(saved) : std::string("(untagged)");
    if (P::kNodeName) {
        const cv::FileNode node = root[P::kNodeName];
        if (!node.empty()) return node;
        DPSYM_FAIL(cv::Error::StsBadArg, "%s holds dpsym %s parameters, not %s: it has no '%s' node", path.c_str(),
                   what.c_str(), P::kTypeName, P::kNodeName);
    }
    if (what != P::kTypeName && !hasAnyNode<P>(root))
        DPSYM_FAIL(cv::Error::StsBadArg, "%s holds dpsym %s parameters, not %s", path.c_str(), what.c_str(),
                   P::kTypeName);
    return root;
}

// Writes p (its node, or its nodes at the root) and the tags.
template <class P>
void saveParams(const std::string& path, const P& p) {
    cv::FileStorage fs = openStorage(path, cv::FileStorage::WRITE);
    fs << "dpsym_format" << kFormatVersion << "dpsym_params" << P::kTypeName;
    if (P::kNodeName) fs << P::kNodeName << "{";
    p.write(fs);
    if (P::kNodeName) fs << "}";
}

// Reads p from a file written by saveParams (or before the tags); absent keys
// keep their values. Does not validate: the caller does, once.
template <class P>
void loadParams(const std::string& path, P& p) {
    cv::FileStorage fs = openStorage(path, cv::FileStorage::READ);
    p.read(paramsNode<P>(fs, path));
}

}  // namespace detail

// Writes `p` to a parameter file (YAML, XML or JSON by the extension), tagged
// with its type and the format version.
template <class P>
void saveParams(const std::string& path, const P& p) {
    detail::saveParams(path, p);
}

// Reads `p` from a file written by saveParams (or by dpsym before the tags)
// and validates it; absent keys keep their values.
template <class P>
void loadParams(const std::string& path, P& p) {
    detail::loadParams(path, p);
    p.validate();
}

}  // namespace dpsym

#endif
