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
#ifndef DPSYM_PARAMS_HPP
#define DPSYM_PARAMS_HPP

#include <cctype>
#include <climits>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "detail/names.hpp"

namespace dpsym {

// The values a number field accepts (an interval, finite unless orInfinity()).
class Accepts {
public:
    constexpr Accepts(double lo, double hi, bool loOpen, bool hiOpen)
        : lo_(lo), hi_(hi), loOpen_(loOpen), hiOpen_(hiOpen) {}

    // Also +infinity (a threshold that never stops).
    constexpr Accepts orInfinity() const {
        Accepts a = *this;
        a.inf_ = true;
        return a;
    }
    // Checked only where `active` (a field that matters only in some modes).
    constexpr Accepts when(bool active) const {
        Accepts a = *this;
        a.active_ = active;
        return a;
    }
    // No check at all (validated by the struct's own validate()).
    static constexpr Accepts anything() {
        Accepts a(-kInf, kInf, false, false);
        a.active_ = false;
        return a;
    }

    // Throws naming `name` when v is not accepted.
    void check(double v, const char* name) const {
        if (!active_) return;
        const bool inRange = !(v < lo_ || v > hi_ || (loOpen_ && v == lo_) || (hiOpen_ && v == hi_));
        if (std::isnan(v) || (std::isinf(v) && !(inf_ && v > 0)) || (std::isfinite(v) && !inRange))
            DPSYM_FAIL(std::isfinite(lo_) && std::isfinite(hi_) ? cv::Error::StsOutOfRange : cv::Error::StsBadArg,
                       "%s must be %s, got %g", name, describe().c_str(), v);
    }
    void check(int v, const char* name) const {
        if (!active_) return;
        if (v < lo_ || v > hi_ || (loOpen_ && v == lo_) || (hiOpen_ && v == hi_))
            DPSYM_FAIL(cv::Error::StsOutOfRange, "%s must be in [%lld, %lld], got %d", name,
                       static_cast<long long>(loOpen_ ? lo_ + 1 : lo_),
                       static_cast<long long>(hi_ >= INT_MAX ? INT_MAX : (hiOpen_ ? hi_ - 1 : hi_)), v);
    }

    // "a finite number >= 0", "a number >= 0", "in (0, 1]", ...
    std::string describe() const {
        const std::string number = inf_ ? "a number" : "a finite number";
        if (lo_ == -kInf && hi_ == kInf) return number;
        if (hi_ == kInf) return number + (loOpen_ ? " > " : " >= ") + cv::format("%g", lo_);
        if (lo_ == -kInf) return number + (hiOpen_ ? " < " : " <= ") + cv::format("%g", hi_);
        return std::string("in ") + (loOpen_ ? "(" : "[") + cv::format("%g, %g", lo_, hi_) + (hiOpen_ ? ")" : "]");
    }
    bool active() const { return active_; }

private:
    static constexpr double kInf = std::numeric_limits<double>::infinity();
    double lo_, hi_;
    bool loOpen_, hiOpen_;
    bool inf_ = false;
    bool active_ = true;
};

namespace accept {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Accepts finite() { return Accepts(-kInf, kInf, false, false); }
constexpr Accepts atLeast(double lo) { return Accepts(lo, kInf, false, false); }
constexpr Accepts above(double lo) { return Accepts(lo, kInf, true, false); }
constexpr Accepts between(double lo, double hi) { return Accepts(lo, hi, false, false); }
constexpr Accepts aboveUpTo(double lo, double hi) { return Accepts(lo, hi, true, false); }  // (lo, hi]
constexpr Accepts anything() { return Accepts::anything(); }
}  // namespace accept

// A field's Python name and its file key(s).
struct FieldName {
    const char* name;
    const char* keys[2] = {nullptr, nullptr};

    FieldName(const char* n) : name(n) {}  // NOLINT: a plain name is the common case
    FieldName(const char* n, const char* key) : name(n), keys{key, nullptr} {}
    FieldName(const char* n, const char* key0, const char* key1) : name(n), keys{key0, key1} {}
    const char* key(int i = 0) const { return keys[i] ? keys[i] : name; }
};
inline FieldName fieldName(const char* name, const char* key) { return {name, key}; }
inline FieldName fieldName(const char* name, const char* key0, const char* key1) { return {name, key0, key1}; }

namespace detail {

// Matches any visitor call: only for detecting a field table.
struct AnyVisit {
    template <class... A>
    void operator()(A&&...) const {}
};
// Whether P has a field table (else a node-valued member reads and writes itself).
template <class P, class = void>
struct HasFields : std::false_type {};
template <class P>
struct HasFields<P, std::void_t<decltype(P::fields(std::declval<P&>(), std::declval<AnyVisit&>()))>>
    : std::true_type {};

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

// ---- reading one value (absent keys keep the member's value)

// What a node holds, for the messages of the strict readers below.
inline std::string nodeKind(const cv::FileNode& n) {
    if (n.isString()) {
        std::string s = static_cast<std::string>(n);
        if (s.size() > 40) s = s.substr(0, 40) + "...";
        for (char& c : s)  // the message stays printable whatever the file holds
            if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
        return "the string '" + s + "'";
    }
    if (n.isSeq()) return "a sequence";
    if (n.isMap()) return "a map";
    if (n.isNone()) return "nothing";
    return "a value of another type";
}

// A file's value is what it says or an error naming the key: a string, a
// sequence or nothing is never read as a number (FileNode's own operators
// would give a default or a huge value silently).
inline void readValue(const cv::FileNode& n, const char* key, double& v) {
    if (n.isMap()) {  // a 1x1 matrix, as cv::omnidir::calibrate writes xi
        cv::Mat m;
        n >> m;
        if (m.total() * m.channels() != 1) DPSYM_FAIL(cv::Error::StsBadSize, "%s must be one number", key);
        m.convertTo(m, CV_64F);
        v = m.at<double>(0);
        return;
    }
    if (!n.isInt() && !n.isReal())
        DPSYM_FAIL(cv::Error::StsBadArg, "%s must be a number, got %s", key, nodeKind(n).c_str());
    v = n.isInt() ? static_cast<double>(static_cast<int>(n)) : static_cast<double>(n);
}
inline void readValue(const cv::FileNode& n, const char* key, int& v) {
    if (n.isInt()) {
        v = static_cast<int>(n);
        return;
    }
    if (!n.isReal()) DPSYM_FAIL(cv::Error::StsBadArg, "%s must be an integer, got %s", key, nodeKind(n).c_str());
    const double d = static_cast<double>(n);  // 41.0 is 41; 40.6 or 1e12 is refused, not rounded or wrapped
    if (!(d == std::floor(d) && d >= INT_MIN && d <= INT_MAX))
        DPSYM_FAIL(cv::Error::StsBadArg, "%s must be an integer in [%d, %d], got %.17g", key, INT_MIN, INT_MAX, d);
    v = static_cast<int>(d);
}
inline void readValue(const cv::FileNode& n, const char* key, bool& v) {
    if (n.isInt() && (static_cast<int>(n) == 0 || static_cast<int>(n) == 1)) {  // as save() writes it
        v = static_cast<int>(n) != 0;
        return;
    }
    if (n.isString()) {
        std::string s = static_cast<std::string>(n);
        for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (s == "true" || s == "false") {
            v = s == "true";
            return;
        }
    }
    DPSYM_FAIL(cv::Error::StsBadArg, "%s must be 0, 1, true or false, got %s", key,
               n.isInt() ? std::to_string(static_cast<int>(n)).c_str() : nodeKind(n).c_str());
}
inline void readValue(const cv::FileNode& n, const char* key, cv::Mat& v) {
    if (!n.isMap()) DPSYM_FAIL(cv::Error::StsBadArg, "%s must be a matrix (an opencv-matrix node), got %s", key,
                               nodeKind(n).c_str());
    n >> v;
}
template <int R, int C>
void readValue(const cv::FileNode& n, const char* key, cv::Matx<double, R, C>& v) {
    if (!n.isMap()) DPSYM_FAIL(cv::Error::StsBadArg, "%s must be a matrix (an opencv-matrix node), got %s", key,
                               nodeKind(n).c_str());
    cv::Mat m;
    n >> m;
    if (C == 1 && m.total() * m.channels() != R)  // a vector: any layout of its R elements
        DPSYM_FAIL(cv::Error::StsBadSize, "%s must have %d elements, got %d", key, R,
                   static_cast<int>(m.total() * m.channels()));
    if (C > 1 && (m.rows != R || m.cols != C || m.channels() != 1))
        DPSYM_FAIL(cv::Error::StsBadSize, "%s must be %dx%d, got %dx%d", key, R, C, m.rows, m.cols);
    m.reshape(1, R).convertTo(m, CV_64F);
    for (int i = 0; i < R * C; ++i) v.val[i] = m.ptr<double>()[i];
}
template <int N>
void readValue(const cv::FileNode& n, const char* key, cv::Vec<double, N>& v) {
    readValue(n, key, static_cast<cv::Matx<double, N, 1>&>(v));
}

// ---- writing one value

inline void writeValue(cv::FileStorage& fs, const char* key, double v) { fs << key << v; }
inline void writeValue(cv::FileStorage& fs, const char* key, int v) { fs << key << v; }
inline void writeValue(cv::FileStorage& fs, const char* key, bool v) { fs << key << static_cast<int>(v); }
inline void writeValue(cv::FileStorage& fs, const char* key, const cv::Mat& v) {
    if (!v.empty()) fs << key << v;  // an absent matrix is no key
}
template <int R, int C>
void writeValue(cv::FileStorage& fs, const char* key, const cv::Matx<double, R, C>& v) {
    fs << key << (C == 1 ? cv::Mat(v).reshape(1, 1) : cv::Mat(v));
}
template <int N>
void writeValue(cv::FileStorage& fs, const char* key, const cv::Vec<double, N>& v) {
    writeValue(fs, key, static_cast<const cv::Matx<double, N, 1>&>(v));
}

// ---- checking one value

inline void checkValue(double v, const char* name, const Accepts& a) { a.check(v, name); }
inline void checkValue(int v, const char* name, const Accepts& a) { a.check(v, name); }
template <int R, int C>
void checkValue(const cv::Matx<double, R, C>& v, const char* name, const Accepts& a) {
    if (!a.active()) return;
    for (int i = 0; i < R * C; ++i) a.check(v.val[i], cv::format("%s[%d]", name, i).c_str());
}

// A node-valued member: a nested table, a type that reads and writes itself,
// or an optional one of those (absent: no node).
template <class T>
void readNode(const cv::FileNode& n, T& v) {
    if constexpr (IsOptional<T>::value) {
        typename T::value_type x = v.value_or(typename T::value_type());
        x.read(n);
        v = x;
    } else {
        v.read(n);
    }
}
template <class T>
void writeNode(cv::FileStorage& fs, const char* key, const T& v) {
    if constexpr (IsOptional<T>::value) {
        if (v) writeNode(fs, key, *v);
    } else {
        fs << key << "{";
        v.write(fs);
        fs << "}";
    }
}
template <class T>
void validateNode(const T& v) {
    if constexpr (IsOptional<T>::value) {
        if (v) v->validate();
    } else {
        v.validate();
    }
}

// The three visitors behind validate(), read() and write().
struct ValidateVisit {
    template <class T>
    void operator()(const T& v, const FieldName& n, const Accepts& a, const char* = nullptr) const {
        if constexpr (std::is_same_v<T, cv::Point2d>) {
            a.check(v.x, n.key(0));
            a.check(v.y, n.key(1));
        } else if constexpr (std::is_same_v<T, cv::Size>) {
            a.check(v.width, n.key(0));
            a.check(v.height, n.key(1));
        } else {
            checkValue(v, n.name, a);
        }
    }
    template <class E, size_t N>
    void operator()(const E& v, const FieldName& n, const std::pair<E, const char*> (&t)[N], const char* = nullptr) const {
        for (const auto& entry : t)
            if (entry.first == v) return;
        DPSYM_FAIL(cv::Error::StsBadArg, "%s has the invalid value %d: expected one of %s", n.name,
                   static_cast<int>(v), enumChoices(t).c_str());
    }
    template <class T>
    void operator()(const T& v, const FieldName&, const char* = nullptr) const {
        if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, cv::Mat>) {
        } else {
            validateNode(v);
        }
    }
};

struct ReadVisit {
    const cv::FileNode& fn;

    template <class T>
    void operator()(T& v, const FieldName& n, const Accepts&, const char* = nullptr) const {
        if constexpr (std::is_same_v<T, cv::Point2d>) {
            if (!fn[n.key(0)].empty()) readValue(fn[n.key(0)], n.key(0), v.x);
            if (!fn[n.key(1)].empty()) readValue(fn[n.key(1)], n.key(1), v.y);
        } else if constexpr (std::is_same_v<T, cv::Size>) {
            if (!fn[n.key(0)].empty()) readValue(fn[n.key(0)], n.key(0), v.width);
            if (!fn[n.key(1)].empty()) readValue(fn[n.key(1)], n.key(1), v.height);
        } else {
            if (!fn[n.key()].empty()) readValue(fn[n.key()], n.key(), v);
        }
    }
    template <class E, size_t N>
    void operator()(E& v, const FieldName& n, const std::pair<E, const char*> (&t)[N], const char* = nullptr) const {
        readEnum(fn, n.key(), t, v);
    }
    template <class T>
    void operator()(T& v, const FieldName& n, const char* = nullptr) const {
        const cv::FileNode node = fn[n.key()];
        if (node.empty()) return;
        if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, cv::Mat>) {
            readValue(node, n.key(), v);
        } else {
            readNode(node, v);
        }
    }
};

struct WriteVisit {
    cv::FileStorage& fs;

    template <class T>
    void operator()(const T& v, const FieldName& n, const Accepts&, const char* = nullptr) const {
        if constexpr (std::is_same_v<T, cv::Point2d>) {
            writeValue(fs, n.key(0), v.x);
            writeValue(fs, n.key(1), v.y);
        } else if constexpr (std::is_same_v<T, cv::Size>) {
            writeValue(fs, n.key(0), v.width);
            writeValue(fs, n.key(1), v.height);
        } else {
            writeValue(fs, n.key(), v);
        }
    }
    template <class E, size_t N>
    void operator()(const E& v, const FieldName& n, const std::pair<E, const char*> (&t)[N], const char* = nullptr) const {
        fs << n.key() << enumName(t, v);
    }
    template <class T>
    void operator()(const T& v, const FieldName& n, const char* = nullptr) const {
        if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, cv::Mat>) {
            writeValue(fs, n.key(), v);
        } else {
            writeNode(fs, n.key(), v);
        }
    }
};

}  // namespace detail

// The checks of every field of the table (a struct's validate() adds the
// checks that relate fields to each other).
template <class P>
void validateFields(const P& p) {
    P::fields(p, detail::ValidateVisit{});
}
// Reads the fields of `fn`; absent keys keep their values.
template <class P>
void readFields(P& p, const cv::FileNode& fn) {
    P::fields(p, detail::ReadVisit{fn});
}
// Writes the fields into the current node of `fs`.
template <class P>
void writeFields(const P& p, cv::FileStorage& fs) {
    P::fields(p, detail::WriteVisit{fs});
}

}  // namespace dpsym

#include "detail/storage.hpp"  // saveParams, loadParams

#endif
