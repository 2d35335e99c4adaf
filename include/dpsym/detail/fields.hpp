// The field-table machinery behind params.hpp (which documents how a struct
// declares its table): Accepts and accept:: (the values a number field
// accepts), FieldName, the reading, writing and checking of one value, the
// visitors behind validate(), read() and write(), and validateFields,
// tableKeys, checkKeys, readFieldValues, readFields, writeFields. The names
// outside dpsym::detail are params.hpp's API: include that header. Included
// by params.hpp and by detail/storage.hpp (parameter files); the stage
// headers include params.hpp.
#ifndef DPSYM_DETAIL_FIELDS_HPP
#define DPSYM_DETAIL_FIELDS_HPP

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <climits>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "errors.hpp"
#include "names.hpp"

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
    // The range checked only where `active` (a field that matters only in
    // some modes); elsewhere the value must still be a number (NaN, and an
    // infinity unless orInfinity(), is refused: a file or a later mode
    // change would carry it into the arithmetic).
    constexpr Accepts when(bool active) const {
        Accepts a = *this;
        a.active_ = active;
        return a;
    }
    // No check at all (validated by the struct's own validate()).
    static constexpr Accepts anything() {
        Accepts a(-kInf, kInf, false, false);
        a.active_ = false;
        a.anything_ = true;
        return a;
    }

    // Throws naming `name` when v is not accepted.
    void check(double v, const char* name) const {
        if (anything_) return;
        if (!active_) {
            if (std::isnan(v) || (std::isinf(v) && !(inf_ && v > 0)))
                DPSYM_FAIL(cv::Error::StsBadArg, "%s must be %s (it is not used in this mode, but is kept), got %g",
                           name, inf_ ? "a number" : "a finite number", v);
            return;
        }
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
    bool anything_ = false;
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

// `s` for a message: printable ASCII, other bytes as \xNN (a message is
// valid UTF-8 whatever a file or a path holds), cut after `max` characters.
inline std::string printable(const std::string& s, size_t max = 200) {
    std::string out;
    for (size_t i = 0; i < s.size() && out.size() < max; ++i) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        if (c >= 0x20 && c < 0x7f) out += static_cast<char>(c);
        else out += cv::format("\\x%02x", c);
    }
    if (out.size() >= max && s.size() > max) out += "...";
    return out;
}

// What a node holds, for the messages of the strict readers below.
inline std::string nodeKind(const cv::FileNode& n) {
    if (n.isString()) return "the string '" + printable(static_cast<std::string>(n), 40) + "'";
    if (n.isSeq()) return "a sequence";
    if (n.isMap()) return "a map";
    if (n.isNone()) return "nothing";
    return "a value of another type";
}

// An opencv-matrix node's rows x cols x channels, checked against its data
// before anything is allocated (a 120-byte file cannot declare a 70000x70000
// matrix): rows and cols integers >= 0, dt one element type, data exactly
// rows * cols * channels numbers. `shape`: rows and cols it must have (-1: any).
inline void checkMatrixNode(const cv::FileNode& n, const char* key, int wantRows = -1, int wantCols = -1) {
    if (!n.isMap())
        DPSYM_FAIL(cv::Error::StsBadArg, "%s must be a matrix (an opencv-matrix node), got %s", key,
                   nodeKind(n).c_str());
    const cv::FileNode rows = n["rows"], cols = n["cols"], dt = n["dt"], data = n["data"];
    if (!rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 0 || static_cast<int>(cols) < 0)
        DPSYM_FAIL(cv::Error::StsBadArg, "%s must be a matrix with integer rows and cols >= 0", key);
    const int r = static_cast<int>(rows), c = static_cast<int>(cols);
    if ((wantRows >= 0 && r != wantRows) || (wantCols >= 0 && c != wantCols))
        DPSYM_FAIL(cv::Error::StsBadSize, "%s must be %dx%d, got %dx%d", key, wantRows, wantCols, r, c);
    const std::string type = dt.isString() ? static_cast<std::string>(dt) : std::string();
    size_t digits = 0;
    while (digits < type.size() && std::isdigit(static_cast<unsigned char>(type[digits]))) ++digits;
    const long long channels = digits ? std::atoll(type.substr(0, std::min<size_t>(digits, 4)).c_str()) : 1;
    if (type.size() != digits + 1 || std::string("ucwsifdh").find(type[digits]) == std::string::npos ||
        digits > 3 || channels < 1 || channels > CV_CN_MAX)
        DPSYM_FAIL(cv::Error::StsBadArg, "%s has the element type dt %s: expected one of u, c, w, s, i, f, d, h "
                   "with a channel count of 1 to %d before it (3u)", key, dt.isString() ? ("'" + printable(type, 20) + "'").c_str() : nodeKind(dt).c_str(), CV_CN_MAX);
    const long long want = static_cast<long long>(r) * c * channels;
    // XML gives one element as a number, not a sequence
    const long long got = data.isSeq() ? static_cast<long long>(data.size())
                          : (data.isInt() || data.isReal()) ? 1 : (data.empty() ? 0 : -1);
    if (got != want)
        DPSYM_FAIL(cv::Error::StsBadSize, "%s declares %dx%d with %lld channel(s), %lld numbers, but its data holds %s",
                   key, r, c, channels, want, got < 0 ? nodeKind(data).c_str() : (std::to_string(got) + " numbers").c_str());
    size_t i = 0;  // OpenCV would read a string as 0
    if (data.isSeq())
        for (cv::FileNodeIterator it = data.begin(); it != data.end(); ++it, ++i)
            if (!(*it).isInt() && !(*it).isReal())
                DPSYM_FAIL(cv::Error::StsBadArg, "%s data[%zu] must be a number, got %s", key, i,
                           nodeKind(*it).c_str());
}

// A file's value is what it says or an error naming the key: a string, a
// sequence or nothing is never read as a number (FileNode's own operators
// would give a default or a huge value silently).
inline void readValue(const cv::FileNode& n, const char* key, double& v) {
    if (n.isMap()) {  // a 1x1 matrix, as cv::omnidir::calibrate writes xi
        checkMatrixNode(n, key, 1, 1);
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
    checkMatrixNode(n, key);
    n >> v;
}
template <int R, int C>
void readValue(const cv::FileNode& n, const char* key, cv::Matx<double, R, C>& v) {
    checkMatrixNode(n, key, C > 1 ? R : -1, C > 1 ? C : -1);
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
// `key` (the node's name) prefixes its messages: "symmetry.threshold must be ...".
template <class T>
void readNode(const cv::FileNode& n, T& v, const char* key = nullptr) {
    try {
        if constexpr (IsOptional<T>::value) {
            typename T::value_type x = v.value_or(typename T::value_type());
            x.read(n);
            v = x;
        } else {
            v.read(n);
        }
    } catch (const cv::Exception& e) {
        if (!key) throw;
        cv::error(e.code, std::string(key) + "." + e.err, e.func.c_str(), e.file.c_str(), e.line);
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
            readNode(node, v, n.key());
        }
    }
};

// The file keys of a table (both keys of a point or size).
struct KeysVisit {
    std::vector<std::string>& out;

    template <class T, class N, class... Rest>
    void operator()(const T&, const N& name, Rest&&...) const {
        const FieldName n(name);
        out.push_back(n.key(0));
        if constexpr (std::is_same_v<T, cv::Point2d> || std::is_same_v<T, cv::Size>) out.push_back(n.key(1));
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
// The file keys of P's table.
template <class P>
std::vector<std::string> tableKeys(const P& p) {
    std::vector<std::string> keys;
    P::fields(p, detail::KeysVisit{keys});
    return keys;
}

// Fails on the first key of the map `fn` that is not in `known`, naming it
// and the known ones (a misspelt key is not silently ignored).
inline void checkKeys(const cv::FileNode& fn, const std::vector<std::string>& known) {
    if (!fn.isMap()) DPSYM_FAIL(cv::Error::StsBadArg, "expected a map of keys, got %s", detail::nodeKind(fn).c_str());
    for (const std::string& k : fn.keys()) {
        if (k == "format" || std::find(known.begin(), known.end(), k) != known.end()) continue;  // cv::Algorithm's tag
        std::string list;
        for (const std::string& c : known) list += (list.empty() ? "" : ", ") + c;
        DPSYM_FAIL(cv::Error::StsBadArg, "%s is not a known key (the keys here are %s)", detail::printable(k).c_str(),
                   list.c_str());
    }
}

// Reads the fields of `fn`; absent keys keep their values; unknown keys are
// not checked (readFields does).
template <class P>
void readFieldValues(P& p, const cv::FileNode& fn) {
    if (!fn.isMap()) DPSYM_FAIL(cv::Error::StsBadArg, "expected a map of keys, got %s", detail::nodeKind(fn).c_str());
    P::fields(p, detail::ReadVisit{fn});
}
// Reads the fields of `fn`; absent keys keep their values; in a named node
// a key of no field is an error. The root of a file is not checked here: it
// may hold other nodes, or another program's keys (the cv::omnidir
// calibration sample's); loadParams checks it where it can.
template <class P>
void readFields(P& p, const cv::FileNode& fn) {
    readFieldValues(p, fn);
    if (fn.isNamed()) checkKeys(fn, tableKeys(p));  // (name() asserts on an unnamed node)
}
// Writes the fields into the current node of `fs`.
template <class P>
void writeFields(const P& p, cv::FileStorage& fs) {
    P::fields(p, detail::WriteVisit{fs});
}

}  // namespace dpsym

#endif
