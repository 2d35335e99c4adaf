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
//
// Strict files (docs/hardening.md): a key that no field declares is an
// error inside every named node a struct reads, and at the root of a file tagged
// with P's own type; the root of an untagged file (older dpsym files, the
// cv::omnidir calibration sample's output) is read as it is but must hold at
// least one of P's keys. Before OpenCV parses anything the bytes are checked:
// at most kMaxFileBytes, nesting at most kMaxNesting levels (OpenCV's parsers
// recurse once per level, and 50,000 levels overflow the stack), not gzip.
#ifndef DPSYM_DETAIL_STORAGE_HPP
#define DPSYM_DETAIL_STORAGE_HPP

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>

#include "errors.hpp"
#include "fields.hpp"  // FieldName, HasFields, printable, tableKeys, checkKeys

namespace dpsym {
namespace detail {

constexpr int kFormatVersion = 1;
constexpr int kMaxNesting = 64;                    // levels of maps and sequences in a file
constexpr size_t kMaxFileBytes = size_t(64) << 20;  // 64 MiB

// Paths: a NUL byte would cut the name (another file read or written), and
// OpenCV would gunzip a .gz name, which the nesting check cannot see into.
inline void checkStoragePath(const std::string& path) {
    if (path.empty()) DPSYM_FAIL(cv::Error::StsBadArg, "path is empty");
    if (path.find('\0') != std::string::npos)
        DPSYM_FAIL(cv::Error::StsBadArg, "path must not contain a NUL byte, got '%s'", printable(path).c_str());
    if (path.size() >= 3 && path.compare(path.size() - 3, 3, ".gz") == 0)
        DPSYM_FAIL(cv::Error::StsBadArg, "%s: compressed (.gz) parameter files are not supported",
                   printable(path).c_str());
}

// Whether the token at t[i] is an integer literal outside 32 bits (OpenCV's
// parsers would wrap 4294967298 to 2): [+-] digits or 0x hex digits, ended by
// a delimiter (else it is a real number or a string). `end` is past its digits.
inline bool integerOverflows(const std::string& t, size_t i, size_t& end) {
    const size_t n = t.size();
    size_t j = i;
    const bool negative = j < n && t[j] == '-';
    if (j < n && (t[j] == '-' || t[j] == '+')) ++j;
    const bool hex = j + 1 < n && t[j] == '0' && (t[j + 1] == 'x' || t[j + 1] == 'X');
    if (hex) j += 2;
    const size_t first = j;
    unsigned long long v = 0;
    bool big = false;
    for (; j < n && (hex ? std::isxdigit(static_cast<unsigned char>(t[j])) : std::isdigit(static_cast<unsigned char>(t[j])));
         ++j) {
        const unsigned d = std::isdigit(static_cast<unsigned char>(t[j])) ? t[j] - '0' : (std::tolower(t[j]) - 'a' + 10);
        v = v * (hex ? 16 : 10) + d;
        if (v > (1ULL << 32)) big = true, v = 1ULL << 32;
    }
    end = j;
    if (j == first) return false;
    if (j < n && !std::strchr(" \t\r\n,]}#<", t[j])) return false;  // 1.5, 1e9, 12abc: not an integer
    return big || v > (negative ? 2147483648ULL : 2147483647ULL);
}

// The deepest nesting of maps and sequences in a FileStorage text, an upper
// bound of what OpenCV's parser will recurse through. XML (first character
// '<'): open minus closed elements. YAML and JSON: flow brackets outside
// strings and comments, plus, in YAML, the block levels of a line (its
// indentation levels and its leading "- "). `badInteger`: where the first
// integer literal outside 32 bits starts, else npos.
inline int nestingDepth(const std::string& t, size_t& badInteger, size_t& badIndent) {
    badInteger = badIndent = std::string::npos;
    auto integerAt = [&](size_t& i) {  // t[i] starts a token: skip a number, note one too large
        size_t end = i;
        if (integerOverflows(t, i, end) && badInteger == std::string::npos) badInteger = i;
        if (end > i) i = end - 1;
    };
    const size_t n = t.size();
    size_t i = t.find_first_not_of(" \t\r\n");
    if (i == std::string::npos) return 0;
    int depth = 0, deepest = 0;
    if (t[i] == '<') {
        size_t text = i;  // where the text after the last tag starts
        while ((i = t.find('<', i)) != std::string::npos) {
            for (size_t k = text; k < i; ++k)
                if ((k == text || std::strchr(" \t\r\n", t[k - 1])) && !std::strchr(" \t\r\n", t[k])) integerAt(k);
            auto skipTo = [&](const char* end) {
                const size_t e = t.find(end, i);
                i = e == std::string::npos ? n : e + std::strlen(end);
            };
            if (t.compare(i, 4, "<!--") == 0) { skipTo("-->"); continue; }
            if (t.compare(i, 9, "<![CDATA[") == 0) { skipTo("]]>"); continue; }
            if (t.compare(i, 2, "<?") == 0) { skipTo("?>"); continue; }
            const bool closing = t.compare(i, 2, "</") == 0, declaration = t.compare(i, 2, "<!") == 0;
            char quote = 0, last = 0;  // the end of the tag, outside quoted attribute values
            for (++i; i < n; ++i) {
                const char c = t[i];
                if (quote) {
                    if (c == quote) quote = 0;
                } else if (c == '"' || c == '\'') {
                    quote = c;
                } else if (c == '>') {
                    break;
                } else if (c != ' ' && c != '\t' && c != '\r' && c != '\n') {
                    last = c;
                }
            }
            text = i + 1;
            if (closing) depth = std::max(depth - 1, 0);
            else if (!declaration && last != '/') deepest = std::max(deepest, ++depth);
        }
        return deepest;
    }
    const bool json = t[i] == '{';
    std::vector<size_t> indents;  // YAML block levels open at the start of the line
    size_t base = std::string::npos;  // the indentation of the first key
    bool lineStart = true;
    int lineDepth = 0;
    for (i = 0; i < n; ++i) {
        if (lineStart) {  // a YAML line outside flow brackets: its indentation levels and "- "
            lineStart = false;
            if (!json && depth == 0) {
                size_t j = i;
                while (j < n && t[j] == ' ') ++j;
                if (j < n && t[j] != '\n' && t[j] != '\r' && t[j] != '#') {
                    const size_t indent = j - i;
                    const bool document = t.compare(j, 3, "---") == 0 || t.compare(j, 3, "...") == 0;
                    const bool marker = document || t[j] == '%';
                    if (!marker && base == std::string::npos) base = indent;
                    // fuzzing: a line left of the first key, or text after a document marker on its
                    // line ("---m:0"), sends OpenCV's YAML parser into an endless loop
                    if (!marker && indent < base && badIndent == std::string::npos) badIndent = j;
                    if (document && badIndent == std::string::npos) {
                        size_t k = j + 3;
                        while (k < n && (t[k] == ' ' || t[k] == '\t' || t[k] == '\r')) ++k;
                        if (k < n && t[k] != '\n' && t[k] != '#') badIndent = j;
                    }
                    while (!indents.empty() && indents.back() >= indent) indents.pop_back();
                    indents.push_back(indent);
                    int dashes = 0;
                    while (j + 1 < n && t[j] == '-' && (t[j + 1] == ' ' || t[j + 1] == '\t')) {
                        ++dashes;
                        for (j += 2; j < n && (t[j] == ' ' || t[j] == '\t');) ++j;
                    }
                    lineDepth = static_cast<int>(indents.size()) + dashes;
                    deepest = std::max(deepest, lineDepth);
                }
                i = j;  // blank lines keep the levels
                if (i >= n) break;
            }
        }
        const char c = t[i];
        if (c == '\n') {
            lineStart = true;
        } else if ((c == '"' || c == '\'') && (i == 0 || std::strchr(" \t[{,:", t[i - 1]))) {  // a string, to its line's end at most
            for (++i; i < n && t[i] != c && t[i] != '\n'; ++i)
                if (c == '"' && t[i] == '\\') ++i;
            if (i < n && t[i] == '\n') lineStart = true;
        } else if (c == '#' && !json && (i == 0 || t[i - 1] == ' ' || t[i - 1] == '\t' || t[i - 1] == '\n')) {
            i = t.find('\n', i);
            if (i == std::string::npos) break;
            lineStart = true;
        } else if (c == '[' || c == '{') {
            deepest = std::max(deepest, lineDepth + ++depth);
        } else if (c == ']' || c == '}') {
            depth = std::max(depth - 1, 0);
        } else if ((c == '-' || c == '+' || std::isdigit(static_cast<unsigned char>(c))) &&
                   (i == 0 || std::strchr(" \t[{,:\n", t[i - 1]))) {
            integerAt(i);
        }
    }
    return deepest;
}

// The key whose value holds position `at` of a FileStorage text, for
// messages: in XML the innermost element opened before it, in YAML and JSON
// the key before the last ':' of its line (quotes removed); empty when the
// line has none (a continued sequence).
inline std::string keyAt(const std::string& t, size_t at) {
    const size_t first = t.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && t[first] == '<') {
        for (size_t lt = t.rfind('<', at); lt != std::string::npos; lt = lt ? t.rfind('<', lt - 1) : std::string::npos) {
            if (lt + 1 < t.size() && !std::strchr("/!?", t[lt + 1])) {
                size_t e = lt + 1;
                while (e < t.size() && !std::strchr(" \t\r\n/>", t[e])) ++e;
                return t.substr(lt + 1, e - lt - 1);
            }
            if (!lt) break;
        }
        return {};
    }
    const size_t ls = at ? t.rfind('\n', at - 1) : std::string::npos;
    const size_t begin = ls == std::string::npos ? 0 : ls + 1;
    const size_t colon = t.rfind(':', at);
    if (colon == std::string::npos || colon < begin) return {};
    size_t e = colon;
    while (e > begin && (t[e - 1] == ' ' || t[e - 1] == '\t')) --e;
    if (e > begin && (t[e - 1] == '"' || t[e - 1] == '\'')) {
        const size_t q = t.rfind(t[e - 1], e - 2);
        if (q != std::string::npos && q >= begin && q + 1 < e - 1) return t.substr(q + 1, e - q - 2);
        return {};
    }
    size_t b = e;
    while (b > begin && !std::strchr(" \t{,[", t[b - 1])) --b;
    return t.substr(b, e - b);
}

// The bytes of a parameter file (of at most maxBytes), or an error naming it.
inline std::string readStorageFile(const std::string& path, size_t maxBytes = kMaxFileBytes) {
    checkStoragePath(path);
    const std::string name = printable(path);
    struct stat st{};
    if (::stat(path.c_str(), &st) != 0)
        DPSYM_FAIL(cv::Error::StsError, "cannot open %s for reading: %s", name.c_str(), std::strerror(errno));
    if (S_ISDIR(st.st_mode)) DPSYM_FAIL(cv::Error::StsError, "cannot read %s: it is a directory", name.c_str());
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) DPSYM_FAIL(cv::Error::StsError, "cannot open %s for reading: %s", name.c_str(), std::strerror(errno));
    std::string text;
    char buf[1 << 16];
    size_t got;
    while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) {
        if (text.size() + got > maxBytes) {
            std::fclose(f);
            DPSYM_FAIL(cv::Error::StsOutOfRange, "cannot read %s: a file of this kind is at most %zu bytes",
                       name.c_str(), maxBytes);
        }
        text.append(buf, got);
    }
    const bool failed = std::ferror(f) != 0;
    const int err = errno;
    std::fclose(f);
    if (failed) DPSYM_FAIL(cv::Error::StsError, "cannot read %s: %s", name.c_str(), std::strerror(err));
    if (text.find_first_not_of(" \t\r\n") == std::string::npos)
        DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: the file is empty", name.c_str());
    if (text.find('\0') != std::string::npos)
        DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: it holds a NUL byte (not a text file)", name.c_str());
    // OpenCV 4.6's XML parser dereferences a null pointer when the text ends
    // with a tag's '=' (an attribute without its value; found by fuzz_map)
    const size_t first = text.find_first_not_of(" \t\r\n"), last = text.find_last_not_of(" \t\r\n");
    if (text[first] == '<' && text[last] == '=')
        DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: line %d: the file ends after '=' inside a tag (an "
                   "attribute without its value)", name.c_str(),
                   1 + static_cast<int>(std::count(text.begin(), text.begin() + last, '\n')));
    size_t badInteger, badIndent;
    const int depth = nestingDepth(text, badInteger, badIndent);
    if (badIndent != std::string::npos)
        DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: line %d is indented less than the first key of the "
                   "file, or has text after a '---' or '...' marker (the keys of the root start in one column, "
                   "each marker alone on its line)", name.c_str(),
                   1 + static_cast<int>(std::count(text.begin(), text.begin() + badIndent, '\n')));
    if (badInteger != std::string::npos) {
        size_t end = badInteger;
        while (end < text.size() && !std::strchr(" \t\r\n,]}#<", text[end])) ++end;
        const std::string key = keyAt(text, badInteger);
        DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: line %d: %s%s%sthe integer %s is outside the 32-bit "
                   "range [-2147483648, 2147483647] that a parameter file holds", name.c_str(),
                   1 + static_cast<int>(std::count(text.begin(), text.begin() + badInteger, '\n')),
                   key.empty() ? "" : "key ", printable(key.substr(0, 80)).c_str(), key.empty() ? "" : ": ",
                   printable(text.substr(badInteger, std::min<size_t>(end - badInteger, 40))).c_str());
    }
    if (depth > kMaxNesting)
        DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: it nests %d levels of maps or sequences, at most %d "
                   "are read", name.c_str(), depth, kMaxNesting);
    return text;
}

// The message of an exception from OpenCV's parser: its parse errors carry
// "<name>(<line>): <reason>" in the function field (the name is the text
// itself when reading from memory), the rest their whole text.
inline std::string openCvMessage(const cv::Exception& e) {
    if (e.code == cv::Error::StsParseError) {
        for (size_t at = e.func.rfind('('); at != std::string::npos; at = at ? e.func.rfind('(', at - 1) : std::string::npos) {
            size_t j = at + 1;
            while (j < e.func.size() && std::isdigit(static_cast<unsigned char>(e.func[j]))) ++j;
            if (j > at + 1 && e.func.compare(j, 2, "):") == 0) {
                std::string reason = e.func.substr(j + 2);
                while (!reason.empty() && reason[0] == ' ') reason.erase(0, 1);
                return "line " + e.func.substr(at + 1, j - at - 1) + ": " + reason + " (OpenCV " + e.err + ")";
            }
        }
    }
    return e.what();
}

// A parsed parameter file (read from memory: the bytes checked are the bytes parsed).
inline cv::FileStorage openForReading(const std::string& path, size_t maxBytes = kMaxFileBytes) {
    const std::string text = readStorageFile(path, maxBytes);
    cv::FileStorage fs;
    try {
        fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    } catch (const cv::Exception& e) {
        DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: %s", printable(path).c_str(),
                   printable(openCvMessage(e)).c_str());
    } catch (const std::exception& e) {  // fuzzing: a key starting with ':' makes the YAML parser ask for
        // a string of negative length (std::length_error 'basic_string::_M_create')
        DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: OpenCV's parser failed (%s): the file is not "
                   "valid YAML, JSON or XML", printable(path).c_str(), printable(e.what()).c_str());
    }
    if (!fs.isOpened()) DPSYM_FAIL(cv::Error::StsParseError, "cannot read %s: not a FileStorage file",
                                   printable(path).c_str());
    return fs;
}

// Every file dpsym writes is written whole or not at all (docs/hardening.md,
// "Files written"; Python's owner of the rule is dpsym/_files.py):
// atomicWrite(path, write) has `write(tmp)` put the new file at a temporary
// name beside it (the same folder, so the same file system; ".<name>.<pid>.<n>.tmp<ext>",
// the extension kept for writers that choose the format by it), flushes it
// to the disk (fsync) and renames it over `path`. A write that fails (a full
// disk, a file size limit) removes the temporary file and leaves the old
// file as it was. A symbolic link is followed (its target is replaced, the
// link kept), an existing file's permission bits are kept; a device or a
// pipe (/dev/stdout) is written directly.
inline std::string temporaryPathBeside(const std::string& target) {
    static std::atomic<unsigned> counter{0};
    const size_t slash = target.rfind('/');
    const std::string dir = slash == std::string::npos ? std::string() : target.substr(0, slash + 1);
    const std::string base = slash == std::string::npos ? target : target.substr(slash + 1);
    const size_t dot = base.rfind('.');
    const std::string ext = dot == std::string::npos || dot == 0 ? std::string() : base.substr(dot);
    return dir + "." + base + "." + std::to_string(static_cast<long>(::getpid())) + "." +
           std::to_string(counter++) + ".tmp" + ext;
}

// Where a write of `path` lands: `target` (a symbolic link's target, the
// link kept; a dangling link is replaced by the file) and `tmp`, the name to
// write at; tmp == target for a device or a pipe (/dev/stdout), written as
// it is since there is nothing to rename over.
struct WriteTarget {
    std::string target, tmp;
    bool direct() const { return tmp == target; }
};

inline WriteTarget writeTargetFor(const std::string& path) {
    if (path.empty()) DPSYM_FAIL(cv::Error::StsBadArg, "path is empty");
    if (path.find('\0') != std::string::npos)
        DPSYM_FAIL(cv::Error::StsBadArg, "path must not contain a NUL byte, got '%s'", printable(path).c_str());
    std::string target = path;
    struct stat st{};
    if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
        if (char* real = ::realpath(path.c_str(), nullptr)) {
            target = real;
            std::free(real);
        }
    }
    if (::stat(target.c_str(), &st) == 0) {
        if (!S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) return {target, target};
        // a file its owner made read-only is not replaced (the rename would not ask its permission)
        if (S_ISREG(st.st_mode) && ::access(target.c_str(), W_OK) != 0)
            DPSYM_FAIL(cv::Error::StsError, "cannot write %s: %s", printable(path).c_str(), std::strerror(errno));
    }
    return {target, temporaryPathBeside(target)};
}

// Flushes the written `t.tmp` to the disk and renames it over `t.target`
// (keeping an existing file's permission bits): 0, else the errno of what
// failed, `t.tmp` then removed and the target left as it was.
inline int putInPlace(const WriteTarget& t) {
    if (t.direct()) return 0;
    struct stat st{};
    if (::stat(t.target.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::chmod(t.tmp.c_str(), st.st_mode & 07777);
    int err = 0;
    const int fd = ::open(t.tmp.c_str(), O_RDONLY);
    if (fd < 0) {
        err = errno;
    } else {
        if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) err = errno;  // EINVAL: cannot be synced
        ::close(fd);
    }
    if (err == 0 && std::rename(t.tmp.c_str(), t.target.c_str()) != 0) err = errno;
    if (err != 0) std::remove(t.tmp.c_str());
    return err;
}

template <class Write>
void atomicWrite(const std::string& path, Write&& write) {
    const WriteTarget t = writeTargetFor(path);
    if (t.direct()) return write(t.target);
    try {
        write(t.tmp);
    } catch (const cv::Exception& e) {
        std::remove(t.tmp.c_str());
        cv::error(e.code, e.err + " (any file there is left as it was)", e.func.c_str(), e.file.c_str(), e.line);
    } catch (...) {
        std::remove(t.tmp.c_str());
        throw;
    }
    if (const int err = putInPlace(t))
        DPSYM_FAIL(cv::Error::StsError, "cannot write %s: %s (any file there is left as it was)",
                   printable(path).c_str(), std::strerror(err));
}

// Writes `text` to `path` (atomicWrite), reporting every failure (a full disk
// shows only at fflush or fclose) and naming `path`.
inline void writeStorageFile(const std::string& path, const std::string& text) {
    atomicWrite(path, [&](const std::string& tmp) {
        const std::string name = printable(path);
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f)
            DPSYM_FAIL(cv::Error::StsError, "cannot open %s for writing: %s", name.c_str(), std::strerror(errno));
        const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
        int err = errno;
        const bool closed = std::fclose(f) == 0;
        if (wrote && !closed) err = errno;
        if (!wrote || !closed)
            DPSYM_FAIL(cv::Error::StsError, "cannot write %s: %s", name.c_str(), std::strerror(err));
    });
}

// A FileStorage writing to memory in the format of path's extension (.xml,
// .json, else YAML, as OpenCV's); writeStorageFile(path, fs.releaseAndGetString())
// puts it on disk, reporting every failure.
inline cv::FileStorage openForWriting(const std::string& path) {
    checkStoragePath(path);
    auto endsWith = [&](const char* s) {
        const size_t k = std::strlen(s);
        if (path.size() < k) return false;
        return std::equal(path.end() - k, path.end(), s, [](char a, char b) { return std::tolower(a) == b; });
    };
    const int format = endsWith(".xml") ? cv::FileStorage::FORMAT_XML
                       : endsWith(".json") ? cv::FileStorage::FORMAT_JSON : cv::FileStorage::FORMAT_YAML;
    return cv::FileStorage(".", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | format);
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

// The keys P reads at the root of its own file: its table's, or P::rootKeys()
// (a struct that reads itself), and the tags; empty: not checked.
template <class P, class = void>
struct HasRootKeys : std::false_type {};
template <class P>
struct HasRootKeys<P, std::void_t<decltype(P::rootKeys())>> : std::true_type {};
template <class P>
std::vector<std::string> rootKeys() {
    std::vector<std::string> keys;
    if constexpr (HasFields<P>::value) keys = tableKeys(P());
    else if constexpr (HasRootKeys<P>::value) keys = P::rootKeys();
    else return keys;
    keys.push_back("dpsym_format");
    keys.push_back("dpsym_params");
    return keys;
}

// Whether an untagged root holds any of P's keys.
template <class P>
bool hasAnyKey(const cv::FileNode& root) {
    const std::vector<std::string> keys = rootKeys<P>();
    if (keys.empty()) return true;
    for (const std::string& k : keys)
        if (!root[k].empty()) return true;
    return false;
}

// Reads p from the node `fn` of its file (a named node checks its own keys,
// readFields); `checkRoot`: fn is the root of a file tagged with P's type,
// whose keys are checked against rootKeys<P>().
template <class P>
void readAt(const cv::FileNode& fn, P& p, bool checkRoot) {
    p.read(fn);
    if (checkRoot) {
        const std::vector<std::string> keys = rootKeys<P>();
        if (!keys.empty()) checkKeys(fn, keys);
    }
}

// The layout version `key` at the root of a file: 0 when absent, else an
// integer (1.0 is 1, as readValue reads an int) from 1 to `newest`, or an
// error naming the file, the key and what it holds.
inline int readFormatTag(const cv::FileNode& root, const char* key, const std::string& path, int newest) {
    const cv::FileNode n = root[key];
    if (n.empty()) return 0;
    int v = 0;
    try {
        readValue(n, key, v);
    } catch (const cv::Exception&) {
        v = 0;
    }
    if (v < 1 || v > newest) {
        const std::string got = n.isInt()    ? std::to_string(static_cast<int>(n))
                                : n.isReal() ? cv::format("%.17g", static_cast<double>(n))
                                             : nodeKind(n);
        DPSYM_FAIL(cv::Error::StsBadArg, "%s has %s %s: this dpsym reads format 1 to %d", printable(path).c_str(),
                   key, got.c_str(), newest);
    }
    return v;
}

// Reads p from its node of `fs`, or fails naming the file.
template <class P>
void readParams(const cv::FileStorage& fs, const std::string& path, P& p) {
    const std::string name = printable(path);
    const cv::FileNode root = fs.root();
    if (!root.isMap()) DPSYM_FAIL(cv::Error::StsBadArg, "%s holds no map of dpsym parameters", name.c_str());
    const cv::FileNode format = root["dpsym_format"];
    if (format.empty()) {  // written before format tags (or by another program): as it was read then
        const cv::FileNode node = P::kNodeName ? root[P::kNodeName] : cv::FileNode();
        if (!node.empty()) return readAt(node, p, false);
        if (!hasAnyKey<P>(root))
            DPSYM_FAIL(cv::Error::StsBadArg, "%s holds no dpsym %s parameters: %snone of its keys", name.c_str(),
                       P::kTypeName, P::kNodeName ? ("no '" + std::string(P::kNodeName) + "' node and ").c_str() : "");
        return readAt(root, p, false);
    }
    readFormatTag(root, "dpsym_format", path, kFormatVersion);
    const cv::FileNode saved = root["dpsym_params"];
    const std::string what = saved.isString() ? printable(static_cast<std::string>(saved)) : std::string("(untagged)");
    if (P::kNodeName) {
        const cv::FileNode node = root[P::kNodeName];
        if (!node.empty()) return readAt(node, p, false);
        DPSYM_FAIL(cv::Error::StsBadArg, "%s holds dpsym %s parameters, not %s: it has no '%s' node", name.c_str(),
                   what.c_str(), P::kTypeName, P::kNodeName);
    }
    if (what != P::kTypeName && !hasAnyNode<P>(root))
        DPSYM_FAIL(cv::Error::StsBadArg, "%s holds dpsym %s parameters, not %s", name.c_str(), what.c_str(),
                   P::kTypeName);
    readAt(root, p, what == P::kTypeName && !P::kNodeName);  // another type's file may hold more than P
}

// Writes p (its node, or its nodes at the root) and the tags, validated
// first; the format by the extension (.xml, .json, else YAML), as OpenCV's.
template <class P>
void saveParams(const std::string& path, const P& p) {
    checkStoragePath(path);
    p.validate();
    cv::FileStorage fs = openForWriting(path);
    fs << "dpsym_format" << kFormatVersion << "dpsym_params" << P::kTypeName;
    if (P::kNodeName) fs << P::kNodeName << "{";
    p.write(fs);
    if (P::kNodeName) fs << "}";
    writeStorageFile(path, fs.releaseAndGetString());
}

// Reads p from a file written by saveParams (or before the tags); absent keys
// keep their values; every error names the file. Does not validate: the caller does, once.
template <class P>
void loadParams(const std::string& path, P& p) {
    cv::FileStorage fs = openForReading(path);
    try {
        readParams(fs, path, p);
    } catch (const cv::Exception& e) {
        const std::string name = printable(path);
        if (e.err.compare(0, name.size(), name) == 0) throw;
        cv::error(e.code, name + ": " + (P::kNodeName ? std::string(P::kNodeName) + "." : std::string()) + e.err,
                  e.func.c_str(), e.file.c_str(), e.line);
    }
}

}  // namespace detail

// Writes `p` to a parameter file (YAML, XML or JSON by the extension), tagged
// with its type and the format version; validates `p` first and reports a
// failed write (a full disk, a missing folder).
template <class P>
void saveParams(const std::string& path, const P& p) {
    detail::saveParams(path, p);
}

// Reads `p` from a file written by saveParams (or by dpsym before the tags)
// and validates it; absent keys keep their values; unknown keys, values of
// the wrong type and parse errors are errors naming the file.
template <class P>
void loadParams(const std::string& path, P& p) {
    detail::loadParams(path, p);
    try {
        p.validate();
    } catch (const cv::Exception& e) {
        cv::error(e.code, detail::printable(path) + ": " + e.err, e.func.c_str(), e.file.c_str(), e.line);
    }
}

}  // namespace dpsym

#endif
