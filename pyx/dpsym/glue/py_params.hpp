// Every parameter struct seen from Python through its field table
// (dpsym/params.hpp): one generic holder, so a Python class needs no code per
// field. _params.pyx turns FieldValue into Python objects and back.
#ifndef DPSYM_PY_PARAMS_HPP
#define DPSYM_PY_PARAMS_HPP

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <dpsym/params.hpp>

namespace dpsym_py {

// What Python knows of a field: its name, how its values look (`kind`), its
// documentation, and for enums the names, for nested structs their type.
struct FieldInfo {
    std::string name, kind, doc, accepts, type;
    std::vector<std::string> choices;
};

struct AnyParams;

// One field's value on its way between Python and C++. kind: "float", "int",
// "bool", "enum" (text), "point" and "size" (2 numbers), "matrix" (3x3) and
// "vector" (4), "mask" (a CV_8UC1 matrix, empty for None), "params" (nested).
struct FieldValue {
    std::string kind;
    double number = 0.0;
    long long integer = 0;
    bool flag = false;
    std::string text;
    std::vector<double> numbers;
    cv::Mat mask;
    std::shared_ptr<AnyParams> nested;
};

// A parameter struct of any type, shared so that a nested struct can be a
// view into its parent (PipelineParams().symmetry.threshold = 5 changes the
// pipeline's parameters).
struct AnyParams {
    virtual ~AnyParams() = default;
    virtual const char* typeName() const = 0;
    virtual std::vector<FieldInfo> fields() const = 0;
    virtual FieldValue get(const std::string& name) = 0;
    virtual void set(const std::string& name, const FieldValue& value) = 0;
    virtual void validate() const = 0;
    virtual void save(const std::string& path) const = 0;
    virtual void load(const std::string& path) = 0;
    virtual std::shared_ptr<AnyParams> copy() const = 0;
    virtual void assign(const void* other) = 0;  // *this = a struct of the same type
    virtual void* raw() = 0;
};

template <class P>
std::shared_ptr<AnyParams> holdParams(std::shared_ptr<P> p);

namespace detail {

using dpsym::Accepts;
using dpsym::FieldName;

template <class T>
constexpr const char* numberKind() {
    if constexpr (std::is_same_v<T, double>) return "float";
    if constexpr (std::is_same_v<T, int>) return "int";
    if constexpr (std::is_same_v<T, cv::Point2d>) return "point";
    if constexpr (std::is_same_v<T, cv::Size>) return "size";
    if constexpr (std::is_same_v<T, cv::Matx33d>) return "matrix";
    if constexpr (std::is_same_v<T, cv::Vec4d>) return "vector";
    return "?";
}

template <class T>
std::vector<double> numbersOf(const T& v) {
    if constexpr (std::is_same_v<T, cv::Point2d>) return {v.x, v.y};
    if constexpr (std::is_same_v<T, cv::Size>) return {double(v.width), double(v.height)};
    if constexpr (std::is_same_v<T, cv::Matx33d> || std::is_same_v<T, cv::Vec4d>)
        return std::vector<double>(v.val, v.val + T::rows * T::cols);
    return {};
}

template <class T>
void fromNumbers(const std::vector<double>& n, const char* name, T& v) {
    const size_t want = std::is_same_v<T, cv::Matx33d> ? 9 : (std::is_same_v<T, cv::Vec4d> ? 4 : 2);
    if (n.size() != want)
        DPSYM_FAIL(cv::Error::StsBadSize, "%s must have %d numbers, got %d", name, int(want), int(n.size()));
    if constexpr (std::is_same_v<T, cv::Point2d>) v = cv::Point2d(n[0], n[1]);
    if constexpr (std::is_same_v<T, cv::Size>) v = cv::Size(int(n[0]), int(n[1]));
    if constexpr (std::is_same_v<T, cv::Matx33d> || std::is_same_v<T, cv::Vec4d>)
        for (size_t i = 0; i < want; ++i) v.val[i] = n[i];
}

template <class T>
struct NestedType {
    static constexpr bool table = dpsym::detail::HasFields<T>::value;
};

struct InfoVisit {
    std::vector<FieldInfo>& out;

    template <class T>
    void operator()(const T&, const FieldName& n, const Accepts& a, const char* doc = nullptr) const {
        out.push_back({n.name, numberKind<T>(), doc ? doc : "", a.active() ? a.describe() : "", "", {}});
    }
    template <class E, size_t N>
    void operator()(const E&, const FieldName& n, const std::pair<E, const char*> (&t)[N],
                    const char* doc = nullptr) const {
        FieldInfo f{n.name, "enum", doc ? doc : "", "", "", {}};
        for (const auto& e : t) f.choices.push_back(e.second);
        out.push_back(f);
    }
    template <class T>
    void operator()(const T&, const FieldName& n, const char* doc = nullptr) const {
        FieldInfo f{n.name, "", doc ? doc : "", "", "", {}};
        if constexpr (std::is_same_v<T, bool>) {
            f.kind = "bool";
        } else if constexpr (std::is_same_v<T, cv::Mat>) {
            f.kind = "mask";
        } else if constexpr (NestedType<T>::table) {
            f.kind = "params";
            f.type = T::kTypeName;
        } else {
            return;  // a node Python does not see field by field (e.g. a mirror model)
        }
        out.push_back(f);
    }
};

// Finds the field `name` and reads or writes it.
template <class P>
struct AccessVisit {
    const std::string& name;
    const std::shared_ptr<P>& owner;
    FieldValue* get;        // reading into *get, or
    const FieldValue* set;  // writing from *set
    bool found = false;

    template <class T>
    void operator()(T& v, const FieldName& n, const Accepts&, const char* = nullptr) {
        if (name != n.name) return;
        found = true;
        if constexpr (std::is_same_v<T, double>) {
            if (get) get->kind = "float", get->number = v;
            if (set) v = set->number;
        } else if constexpr (std::is_same_v<T, int>) {
            if (get) get->kind = "int", get->integer = v;
            if (set) v = static_cast<int>(set->integer);
        } else {
            if (get) get->kind = numberKind<T>(), get->numbers = numbersOf(v);
            if (set) fromNumbers(set->numbers, n.name, v);
        }
    }
    template <class E, size_t N>
    void operator()(E& v, const FieldName& n, const std::pair<E, const char*> (&t)[N], const char* = nullptr) {
        if (name != n.name) return;
        found = true;
        if (get) get->kind = "enum", get->text = dpsym::detail::enumName(t, v);
        if (set) v = dpsym::detail::enumFromName(t, set->text, n.name);
    }
    template <class T>
    void operator()(T& v, const FieldName& n, const char* = nullptr) {
        if (name != n.name) return;
        if constexpr (std::is_same_v<T, bool>) {
            found = true;
            if (get) get->kind = "bool", get->flag = v;
            if (set) v = set->flag;
        } else if constexpr (std::is_same_v<T, cv::Mat>) {
            found = true;
            if (get) get->kind = "mask", get->mask = v.clone();
            if (set) v = set->mask.clone();  // the struct owns its copy: it may outlive the array
        } else if constexpr (NestedType<T>::table) {
            found = true;
            if (get) get->kind = "params", get->nested = holdParams(std::shared_ptr<T>(owner, &v));
            if (set) {
                if (!set->nested || std::string(set->nested->typeName()) != T::kTypeName)
                    DPSYM_FAIL(cv::Error::StsBadArg, "%s must be a %s", n.name, T::kTypeName);
                v = *static_cast<const T*>(set->nested->raw());
            }
        }
    }
};

}  // namespace detail

template <class P>
struct HeldParams final : AnyParams {
    std::shared_ptr<P> p;
    explicit HeldParams(std::shared_ptr<P> q) : p(std::move(q)) {}

    const char* typeName() const override { return P::kTypeName; }
    std::vector<FieldInfo> fields() const override {
        std::vector<FieldInfo> out;
        P::fields(*p, detail::InfoVisit{out});
        return out;
    }
    FieldValue get(const std::string& name) override {
        FieldValue v;
        access(name, &v, nullptr);
        return v;
    }
    void set(const std::string& name, const FieldValue& v) override { access(name, nullptr, &v); }
    void validate() const override { p->validate(); }
    void save(const std::string& path) const override { dpsym::saveParams(path, *p); }
    void load(const std::string& path) override { dpsym::loadParams(path, *p); }
    std::shared_ptr<AnyParams> copy() const override { return holdParams(std::make_shared<P>(*p)); }
    void assign(const void* other) override { *p = *static_cast<const P*>(other); }
    void* raw() override { return p.get(); }

private:
    void access(const std::string& name, FieldValue* get, const FieldValue* set) {
        detail::AccessVisit<P> v{name, p, get, set};
        P::fields(*p, v);
        if (!v.found) DPSYM_FAIL(cv::Error::StsBadArg, "%s has no field '%s'", P::kTypeName, name.c_str());
    }
};

template <class P>
std::shared_ptr<AnyParams> holdParams(std::shared_ptr<P> p) {
    return std::make_shared<HeldParams<P>>(std::move(p));
}

// The C++ struct of `a`, which must be a P.
template <class P>
P& paramsAs(AnyParams& a) {
    if (std::string(a.typeName()) != P::kTypeName)
        DPSYM_FAIL(cv::Error::StsBadArg, "expected %s, got %s", P::kTypeName, a.typeName());
    return *static_cast<P*>(a.raw());
}

}  // namespace dpsym_py

#endif
