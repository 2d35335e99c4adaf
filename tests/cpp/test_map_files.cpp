// Place-map files and every file the library writes (docs/hardening.md,
// "Hardening II"): a failed write keeps the old file (written beside it and
// renamed into place), labels round-trip in YAML, XML and JSON or are
// refused at add naming the label, and the map reader trusts nothing of a
// file before checking it (declared sizes against the data, width, count,
// unknown keys, the format versions written as 1.0).
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include <dirent.h>
#include <gtest/gtest.h>

#include <dpsym/dpsym.hpp>

#include "test_util.hpp"

using dpsym::LocalisationParams;
using dpsym::PlaceMap;
using dpsym::PlacePose;
using dpsym_test::expectCvError;

namespace {

std::string tempPath(const char* name) { return testing::TempDir() + name; }

cv::Ptr<PlaceMap> mapOf(int places, int width = 40, int bands = 1) {
    LocalisationParams p;
    p.bands = bands;
    auto map = PlaceMap::create(p);
    cv::RNG rng(5);
    for (int i = 0; i < places; ++i) {
        cv::Mat d(bands, width, CV_64F);
        rng.fill(d, cv::RNG::UNIFORM, -1.0, 1.0);
        map->add(d, "place " + std::to_string(i), PlacePose{1.0 * i, 2.0, 3.0});
    }
    return map;
}

void writeText(const std::string& path, const std::string& text) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_TRUE(f);
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
}

std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// The names in the folder of `path` that start with '.' + its base name:
// the temporary files of a write that should be gone.
int leftovers(const std::string& path) {
    const size_t slash = path.rfind('/');
    const std::string dir = path.substr(0, slash), base = "." + path.substr(slash + 1);
    int n = 0;
    if (DIR* d = opendir(dir.c_str())) {
        while (const dirent* e = readdir(d))
            if (std::string(e->d_name).compare(0, base.size(), base) == 0) ++n;
        closedir(d);
    }
    return n;
}

// Runs f with the process's file size limit at `bytes` (SIGXFSZ ignored:
// the write fails with EFBIG instead of killing the test), then restores it.
template <class F>
void underFileSizeLimit(rlim_t bytes, F&& f) {
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    void (*previous)(int) = signal(SIGXFSZ, SIG_IGN);
    rlimit lim = old;
    lim.rlim_cur = bytes;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &lim), 0);
    try {
        f();
    } catch (...) {
        setrlimit(RLIMIT_FSIZE, &old);
        signal(SIGXFSZ, previous);
        throw;
    }
    setrlimit(RLIMIT_FSIZE, &old);
    signal(SIGXFSZ, previous);
}

// n arrows (U+2192, three bytes each in UTF-8)
std::string arrows(int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += "\xe2\x86\x92";
    return s;
}

const char* kHeader =
    "%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: PlaceMap\ndpsym_map_format: 1\n"
    "localisation:\n  descriptor: axes\n  bands: 1\n  fourier_coefficients: 16\n  candidates: 64\n";

}  // namespace

// ---------------------------------------------------------------- 1. data lost on save

TEST(MapFiles, AFailedSaveKeepsTheOldMap) {
    for (const char* ext : {".yml", ".xml", ".json"}) {
        const std::string path = tempPath((std::string("full_disk_map") + ext).c_str());
        mapOf(3)->save(path);
        const std::string before = readText(path);
        auto bigger = mapOf(200);
        // the old map fits under the limit, the new one does not: the write fails half-way
        underFileSizeLimit(before.size() + 4096, [&] {
            expectCvError([&] { bigger->save(path); }, {cv::Error::StsError}, {"cannot write", path.c_str()},
                          "the write past the file size limit");
        });
        EXPECT_EQ(readText(path), before) << ext;
        EXPECT_EQ(PlaceMap::load(path)->size(), 3) << ext;
        EXPECT_EQ(leftovers(path), 0) << "the temporary file is removed";
        bigger->save(path);  // without the limit it replaces the old map
        EXPECT_EQ(PlaceMap::load(path)->size(), 200);
        EXPECT_EQ(leftovers(path), 0);
        std::remove(path.c_str());
    }
}

TEST(MapFiles, AFailedParamsSaveKeepsTheOldFile) {
    const std::string path = tempPath("full_disk_params.yml");
    dpsym::SymmetryParams p;
    dpsym::saveParams(path, p);
    const std::string before = readText(path);
    underFileSizeLimit(16, [&] {
        expectCvError([&] { dpsym::saveParams(path, dpsym::PipelineParams()); }, {cv::Error::StsError},
                      {"cannot write", path.c_str()}, "the write past the file size limit");
    });
    EXPECT_EQ(readText(path), before);
    EXPECT_EQ(leftovers(path), 0);
    std::remove(path.c_str());
}

TEST(MapFiles, SaveReplacesTheTargetOfASymlinkAndKeepsItsMode) {
    const std::string target = tempPath("map_target.yml"), linkPath = tempPath("map_link.yml");
    std::remove(linkPath.c_str());
    mapOf(1)->save(target);
    ASSERT_EQ(chmod(target.c_str(), 0640), 0);
    ASSERT_EQ(symlink(target.c_str(), linkPath.c_str()), 0);
    mapOf(4)->save(linkPath);
    struct stat st{};
    ASSERT_EQ(lstat(linkPath.c_str(), &st), 0);
    EXPECT_TRUE(S_ISLNK(st.st_mode)) << "the link stays a link";
    EXPECT_EQ(PlaceMap::load(target)->size(), 4);
    ASSERT_EQ(stat(target.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0640u);
    std::remove(linkPath.c_str());
    std::remove(target.c_str());
}

// A rename asks only the folder's permission: a file its owner made
// read-only would be replaced behind its back. It is refused, as writing into
// it was. Root writes anything, so the save runs in a child as nobody.
TEST(MapFiles, AReadOnlyFileIsNotReplaced) {
    if (geteuid() != 0) GTEST_SKIP() << "needs root to run the save as another user";
    char folderTemplate[] = "/tmp/dpsym_read_only_XXXXXX";
    ASSERT_TRUE(mkdtemp(folderTemplate));
    const std::string folder = folderTemplate, path = folder + "/map.yml";
    ASSERT_EQ(chmod(folder.c_str(), 0777), 0);
    writeText(path, "the old map");
    ASSERT_EQ(chown(path.c_str(), 65534, 65534), 0);
    ASSERT_EQ(chmod(path.c_str(), 0444), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        if (setgid(65534) != 0 || setuid(65534) != 0) _exit(3);
        try {
            mapOf(2)->save(path);
        } catch (const cv::Exception& e) {
            _exit(e.err.find("cannot write " + path + ": Permission denied") != std::string::npos ? 0 : 2);
        }
        _exit(1);  // saved over it
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "1: the read-only file was replaced; 2: another message; 3: no setuid";
    EXPECT_EQ(readText(path), "the old map");
    EXPECT_EQ(leftovers(path), 0);
    std::remove(path.c_str());
    rmdir(folder.c_str());
}

TEST(MapFiles, SavingIntoAMissingFolderNamesThePath) {
    const std::string path = tempPath("no_such_folder_dpsym/map.yml");
    expectCvError([&] { mapOf(1)->save(path); }, {cv::Error::StsError}, {"cannot", path.c_str()}, "missing folder");
}

// ---------------------------------------------------------------- 2. labels

TEST(MapFiles, LabelsRoundTripInEveryFormat) {
    const std::vector<std::string> labels = {
        "a\"b", "[x", "{y", "x]", "a: b", "#c", "a,b", "bs\\x", "<x>&amp;", "- x", "1", "1.5", "true", "null",
        "~", "", "\xc3\xa9t\xc3\xa9 \xe2\x86\x92 \xf0\x9f\x8f\xa0", "quote at the end'", "x\"", "%x",
        "\"opened", "'opened", "\"mixed'", "'a\"", "a\"b'c", std::string(1024, 'l'), std::string(1024, '\\'),
        std::string(1024, '"').replace(0, 1, "x"), arrows(341) + "x"};
    for (const char* ext : {".yml", ".xml", ".json"}) {
        auto map = PlaceMap::create();
        for (const std::string& l : labels) map->add(cv::Mat(1, 8, CV_64F, cv::Scalar(l.size())), l);
        const std::string path = tempPath((std::string("labels") + ext).c_str());
        map->save(path);
        auto back = PlaceMap::load(path);
        ASSERT_EQ(back->size(), static_cast<int>(labels.size())) << ext;
        for (size_t i = 0; i < labels.size(); ++i) EXPECT_EQ(back->label(static_cast<int>(i)), labels[i]) << ext;
        std::remove(path.c_str());
    }
}

// XML writes a sequence of one string as that string and an empty one as
// nothing: a map of one place, or of none, did not load from .xml.
TEST(MapFiles, MapsOfOnePlaceAndOfNoneLoadInEveryFormat) {
    for (const char* ext : {".yml", ".xml", ".json"}) {
        const std::string path = tempPath((std::string("one_place") + ext).c_str());
        for (const std::string& label : {std::string("only"), std::string(""), std::string("a b"), std::string("7")}) {
            auto map = PlaceMap::create();
            map->add(cv::Mat(1, 8, CV_64F, cv::Scalar(2)), label, PlacePose{1, 2, 3});
            map->save(path);
            auto back = PlaceMap::load(path);
            ASSERT_EQ(back->size(), 1) << ext;
            EXPECT_EQ(back->label(0), label) << ext;
            ASSERT_TRUE(back->pose(0)) << ext;
            EXPECT_EQ(back->pose(0)->y, 2.0) << ext;
        }
        PlaceMap::create()->save(path);
        EXPECT_EQ(PlaceMap::load(path)->size(), 0) << ext;
        std::remove(path.c_str());
    }
}

TEST(MapFiles, LabelsThatCannotRoundTripAreRefusedAtAdd) {
    auto map = PlaceMap::create();
    const cv::Mat d(1, 8, CV_64F, cv::Scalar(1));
    struct Case {
        std::string label;
        const char* why;
    };
    const std::vector<Case> cases = {
        {"trailing ", "start or end with a space"},
        {" leading", "start or end with a space"},
        {std::string("nul\0byte", 8), "control character"},
        {"tab\there", "control character"},
        {"line\nbreak", "control character"},
        {std::string(1025, 'x'), "at most 1024 bytes"},
        {"caf\xe9", "not valid UTF-8"},
        {"\xff\xfe", "not valid UTF-8"},
        {"\xed\xa0\x80", "not valid UTF-8"},  // a UTF-16 surrogate
        {"\xc0\xaf", "not valid UTF-8"},      // overlong
        {std::string(5000, 'x'), "at most 1024 bytes"},
        {arrows(342), "at most 1024 bytes"},
        {"\"quoted\"", "start and end with the same quote"},
        {"'quoted'", "start and end with the same quote"},
        {"'", "start and end with the same quote"},
        {"\"", "start and end with the same quote"},
    };
    for (const Case& c : cases)
        expectCvError([&] { map->add(d, c.label); }, {cv::Error::StsBadArg},
                      {"label", dpsym::detail::printable(c.label, 40).c_str(), c.why}, c.why);
    EXPECT_EQ(map->size(), 0);
}

TEST(MapFiles, LabelsThatAreNotStringsAreAnErrorNamingThePlace) {
    const std::string path = tempPath("number_labels.yml");
    const std::string places =
        "places:\n  count: 2\n  width: 3\n  labels: [a, %s]\n"
        "  poses: !!opencv-matrix\n    rows: 2\n    cols: 4\n    dt: d\n    data: [0, 0, 0, 0, 0, 0, 0, 0]\n"
        "  descriptors: !!opencv-matrix\n    rows: 2\n    cols: 3\n    dt: d\n    data: [1, 2, 3, 4, 5, 6]\n";
    for (const char* label : {"12", "1.5", "[x, y]", "{k: v}"}) {
        writeText(path, kHeader + cv::format(places.c_str(), label));
        expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsParseError, cv::Error::StsBadArg},
                      {path.c_str(), "place 1", "label"}, label);
    }
    writeText(path, kHeader + cv::format(places.c_str(), "\"b\""));
    EXPECT_EQ(PlaceMap::load(path)->label(1), "b");  // the template itself loads
    std::remove(path.c_str());
}

// ---------------------------------------------------------------- 3. map files trusted too far

TEST(MapFiles, DeclaredSizesAreCheckedAgainstTheDataBeforeAllocating) {
    const std::string path = tempPath("huge_declared.yml");
    // 100000 x 100000 float64 would be 80 GB: refused from the 6 numbers of its data
    writeText(path, std::string(kHeader) +
                        "places:\n  count: 100000\n  width: 100000\n  labels: [a]\n"
                        "  poses: !!opencv-matrix\n    rows: 100000\n    cols: 4\n    dt: d\n    data: [0, 0, 0, 0]\n"
                        "  descriptors: !!opencv-matrix\n    rows: 100000\n    cols: 100000\n    dt: d\n"
                        "    data: [1, 2, 3, 4, 5, 6]\n");
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsParseError, cv::Error::StsBadSize},
                  {path.c_str(), "count"}, "count against the labels");
    writeText(path, std::string(kHeader) +
                        "places:\n  count: 1\n  width: 100000\n  labels: [a]\n"
                        "  poses: !!opencv-matrix\n    rows: 1\n    cols: 4\n    dt: d\n    data: [0, 0, 0, 0]\n"
                        "  descriptors: !!opencv-matrix\n    rows: 1\n    cols: 100000\n    dt: d\n"
                        "    data: [1, 2, 3, 4, 5, 6]\n");
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadSize},
                  {path.c_str(), "places.descriptors", "100000", "6 numbers"}, "declared against the data");
    std::remove(path.c_str());
}

TEST(MapFiles, AMatrixCutShortIsAnErrorNamingIt) {
    const std::string path = tempPath("cut_short.yml");
    writeText(path, std::string(kHeader) +
                        "places:\n  count: 2\n  width: 3\n  labels: [a, b]\n"
                        "  poses: !!opencv-matrix\n    rows: 2\n    cols: 4\n    dt: d\n    data: [0, 0, 0, 0, 0, 0, 0, 0]\n"
                        "  descriptors: !!opencv-matrix\n    rows: 2\n    cols: 3\n    dt: d\n    data: [1, 2, 3, 4]\n");
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadSize},
                  {path.c_str(), "places.descriptors", "6 numbers", "4 numbers"}, "cut short");
    // and a saved map whose end is lost
    mapOf(5)->save(path);
    const std::string whole = readText(path);
    writeText(path, whole.substr(0, whole.size() * 3 / 4));
    try {
        PlaceMap::load(path);
        ADD_FAILURE() << "a map cut short loaded";
    } catch (const cv::Exception& e) {
        EXPECT_NE(e.err.find(path), std::string::npos) << e.err;
        EXPECT_EQ(e.err.find("Assertion"), std::string::npos) << e.err;
    }
    std::remove(path.c_str());
}

TEST(MapFiles, WidthCountAndKeysAreCrossChecked) {
    const std::string path = tempPath("cross_checked.yml");
    const std::string poses =
        "  poses: !!opencv-matrix\n    rows: 2\n    cols: 4\n    dt: d\n    data: [0, 0, 0, 0, 0, 0, 0, 0]\n";
    const std::string desc =
        "  descriptors: !!opencv-matrix\n    rows: 2\n    cols: 3\n    dt: d\n    data: [1, 2, 3, 4, 5, 6]\n";
    writeText(path, std::string(kHeader) + "places:\n  count: 2\n  width: 5\n  labels: [a, b]\n" + poses + desc);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadSize, cv::Error::StsParseError},
                  {path.c_str(), "width 5", "3"}, "width against the descriptors");
    writeText(path, std::string(kHeader) + "places:\n  count: 2\n  width: 3\n  labels: [a, b]\n  colour: red\n" +
                        poses + desc);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {path.c_str(), "places", "colour"},
                  "an unknown key in the places");
    writeText(path, std::string(kHeader) + "extra: 1\nplaces:\n  count: 2\n  width: 3\n  labels: [a, b]\n" +
                        poses + desc);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {path.c_str(), "extra"},
                  "an unknown key at the root");
    writeText(path, std::string(kHeader) + "places:\n  count: 2.5\n  width: 3\n  labels: [a, b]\n" + poses + desc);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {path.c_str(), "places.count", "2.5"},
                  "a count that is no integer");
    writeText(path, std::string(kHeader) + "places:\n  count: 0\n  width: 3\n  labels: []\n" + poses + desc);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsParseError, cv::Error::StsBadSize},
                  {path.c_str(), "count 0"}, "an empty map with places");
    const std::string flagged =
        "  poses: !!opencv-matrix\n    rows: 2\n    cols: 4\n    dt: d\n    data: [0, 0, 0, 0, 7, 0, 0, 0]\n";
    writeText(path, std::string(kHeader) + "places:\n  count: 2\n  width: 3\n  labels: [a, b]\n" + flagged + desc);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsParseError, cv::Error::StsBadArg},
                  {path.c_str(), "place 1", "pose"}, "a pose flag other than 0 and 1");
    const std::string floats =
        "  descriptors: !!opencv-matrix\n    rows: 2\n    cols: 3\n    dt: f\n    data: [1, 2, 3, 4, 5, 6]\n";
    writeText(path, std::string(kHeader) + "places:\n  count: 2\n  width: 3\n  labels: [a, b]\n" + poses + floats);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsParseError, cv::Error::StsUnsupportedFormat},
                  {path.c_str(), "places.descriptors", "float64"}, "float32 descriptors");
    std::remove(path.c_str());
}

TEST(MapFiles, FormatVersionsWrittenAsRealsAreRead) {
    const std::string path = tempPath("real_format.yml");
    const std::string places = "places:\n  count: 0\n  width: 0\n  labels: []\n";
    writeText(path, "%YAML:1.0\n---\ndpsym_format: 1.0\ndpsym_params: PlaceMap\ndpsym_map_format: 1.0\n"
                    "localisation:\n  descriptor: axes\n" + places);
    EXPECT_EQ(PlaceMap::load(path)->size(), 0);
    writeText(path, "%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: PlaceMap\ndpsym_map_format: 1.5\n"
                    "localisation:\n  descriptor: axes\n" + places);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {path.c_str(), "dpsym_map_format", "1.5"},
                  "a format 1.5");
    writeText(path, "%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: PlaceMap\ndpsym_map_format: one\n"
                    "localisation:\n  descriptor: axes\n" + places);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {path.c_str(), "dpsym_map_format", "one"},
                  "a format that is a word");
    writeText(path, "%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: PlaceMap\n"
                    "localisation:\n  descriptor: axes\n" + places);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {path.c_str(), "dpsym_map_format", "absent"},
                  "no map format");
    // a parameter file's dpsym_format written as 1.0
    writeText(path, "%YAML:1.0\n---\ndpsym_format: 1.0\ndpsym_params: SymmetryParams\nsymmetry:\n  max_radius: 7\n");
    dpsym::SymmetryParams p;
    dpsym::loadParams(path, p);
    EXPECT_EQ(p.maxRadius, 7);
    std::remove(path.c_str());
}

// ---------------------------------------------------------------- findings of fuzz/fuzz_map.cpp

// Finding 1: a descriptor value (or a pose) of -0 came back as +0 (OpenCV
// writes an integral double as "%d."), so a saved map did not load back bit
// for bit; add keeps -0 as 0.
TEST(MapFiles, ANegativeZeroLoadsBackBitForBit) {
    for (const char* ext : {".yml", ".xml", ".json"}) {
        auto map = PlaceMap::create();
        cv::Mat d = (cv::Mat_<double>(1, 4) << -0.0, 0.5, -0.25, 1.0);
        map->add(d, "a", PlacePose{-0.0, 1.0, -0.0});
        const std::string path = tempPath((std::string("negative_zero") + ext).c_str());
        map->save(path);
        auto back = PlaceMap::load(path);
        const cv::Mat a = map->descriptor(0), b = back->descriptor(0);
        EXPECT_EQ(std::memcmp(a.data, b.data, 4 * sizeof(double)), 0) << ext;
        EXPECT_FALSE(std::signbit(a.at<double>(0))) << ext;
        EXPECT_FALSE(std::signbit(map->pose(0)->x)) << ext;
        EXPECT_FALSE(std::signbit(back->pose(0)->heading)) << ext;
        std::remove(path.c_str());
    }
}

// Finding 2: an XML file that ends with a tag's '=' (an attribute without its
// value) crashed OpenCV 4.6's parser (a null pointer), for parameter files too:
// refused before parsing.
TEST(MapFiles, AnXmlFileEndingAfterEqualsIsAParseError) {
    const std::string path = tempPath("ends_after_equals.xml");
    for (const char* text : {"<?xml version=", "<?xml v=  \n", "<?xml version=\"1.0\"?>\n<opencv_storage>\n<a b =\n"}) {
        writeText(path, text);
        expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsParseError},
                      {path.c_str(), "ends after '=' inside a tag"}, text);
        dpsym::SymmetryParams p;
        expectCvError([&] { dpsym::loadParams(path, p); }, {cv::Error::StsParseError},
                      {path.c_str(), "ends after '=' inside a tag"}, text);
    }
    writeText(path, "<?xml version=\"1.0\"?>\n<opencv_storage>\n<symmetry><max_radius>7</max_radius></symmetry>\n"
                    "</opencv_storage>\n");
    dpsym::SymmetryParams p;
    dpsym::loadParams(path, p);  // '=' elsewhere is fine
    EXPECT_EQ(p.maxRadius, 7);
    std::remove(path.c_str());
}

// ---------------------------------------------------------------- settings (map format 2, issue 23)

namespace {

dpsym::MapSettings someSettings() {
    dpsym::MapSettings s;
    s.frontEnd.kind = dpsym::MapFrontEndKind::Hyperbolic;
    s.frontEnd.width = 360;
    s.frontEnd.height = 48;
    s.frontEnd.minElevation = -35.5;
    s.frontEnd.maxElevation = 12.25;
    s.frontEnd.inner = 0.3;
    s.frontEnd.annulus = dpsym::PolarUnwrap{{101.5, 99.0}, 12.0, 88.0};
    s.frontEnd.hyperbolic.a = 21.0;
    s.frontEnd.hyperbolic.b = 33.0;
    s.frontEnd.hyperbolic.f = 410.0;
    s.frontEnd.hyperbolic.centre = {160.5, 121.0};
    s.frontEnd.omnidir.xi = 0.75;
    s.frontEnd.omnidir.K = cv::Matx33d(150.0, 0.5, 161.0, 0.0, 151.0, 119.0, 0.0, 0.0, 1.0);
    s.frontEnd.omnidir.D = cv::Vec4d(0.01, -0.02, 0.001, 0.002);
    s.pipeline.symmetry.threshold = 37.5;
    s.pipeline.symmetry.band = 5;
    s.pipeline.symmetry.maxRadius = 20;
    s.pipeline.axes.radius = 3;
    s.pipeline.hysteresis.low = 3.0;
    s.pipeline.hysteresis.high = 9.0;
    return s;
}

void expectSomeSettings(const std::optional<dpsym::MapSettings>& got, const std::string& what) {
    SCOPED_TRACE(what);
    ASSERT_TRUE(got.has_value());
    const dpsym::MapFrontEndParams& f = got->frontEnd;
    EXPECT_EQ(f.kind, dpsym::MapFrontEndKind::Hyperbolic);
    EXPECT_EQ(f.width, 360);
    EXPECT_EQ(f.height, 48);
    EXPECT_EQ(f.minElevation, -35.5);
    EXPECT_EQ(f.maxElevation, 12.25);
    EXPECT_EQ(f.inner, 0.3);
    EXPECT_EQ(f.annulus.centre, cv::Point2d(101.5, 99.0));
    EXPECT_EQ(f.annulus.innerRadius, 12.0);
    EXPECT_EQ(f.annulus.outerRadius, 88.0);
    EXPECT_EQ(f.hyperbolic.a, 21.0);
    EXPECT_EQ(f.hyperbolic.b, 33.0);
    EXPECT_EQ(f.hyperbolic.f, 410.0);
    EXPECT_EQ(f.hyperbolic.centre, cv::Point2d(160.5, 121.0));
    EXPECT_EQ(f.omnidir.xi, 0.75);
    EXPECT_EQ(f.omnidir.K(0, 1), 0.5);
    EXPECT_EQ(f.omnidir.K(1, 2), 119.0);
    EXPECT_EQ(f.omnidir.D[3], 0.002);
    const dpsym::PipelineParams& p = got->pipeline;
    EXPECT_EQ(p.symmetry.threshold, 37.5);
    EXPECT_EQ(p.symmetry.band, 5);
    EXPECT_EQ(p.symmetry.maxRadius, 20);
    EXPECT_EQ(p.symmetry.border, dpsym::Border::Wrap);
    EXPECT_EQ(p.axes.radius, 3);
    EXPECT_EQ(p.hysteresis.low, 3.0);
    EXPECT_EQ(p.hysteresis.high, 9.0);
}

}  // namespace

TEST(MapFiles, SettingsRoundTripInEveryFormat) {
    for (const char* ext : {".yml", ".xml", ".json"}) {
        const std::string path = tempPath((std::string("settings") + ext).c_str());
        auto map = mapOf(3, 12, 2);
        map->setSettings(someSettings());
        map->save(path);
        EXPECT_NE(readText(path).find("dpsym_map_format"), std::string::npos);
        auto back = PlaceMap::load(path);
        expectSomeSettings(back->getSettings(), ext);
        EXPECT_EQ(back->size(), 3);
        EXPECT_EQ(back->label(2), "place 2");
        // a map without settings stays without
        auto plain = mapOf(2, 12);
        plain->save(path);
        EXPECT_FALSE(PlaceMap::load(path)->getSettings().has_value()) << ext;
        // and an empty map keeps its settings too
        PlaceMap::create(LocalisationParams(), someSettings())->save(path);
        expectSomeSettings(PlaceMap::load(path)->getSettings(), std::string("empty ") + ext);
        std::remove(path.c_str());
    }
}

TEST(MapFiles, SavedMapsAreFormat2) {
    const std::string path = tempPath("format2.yml");
    mapOf(1)->save(path);
    EXPECT_NE(readText(path).find("dpsym_map_format: 2\n"), std::string::npos);
    std::remove(path.c_str());
}

TEST(MapFiles, AMapOfFormat1LoadsWithoutSettings) {
    // as dpsym wrote maps before the settings (fuzz/corpus/map/one_place.yml)
    const std::string path = tempPath("format1.yml");
    const std::string places =
        "places:\n  count: 1\n  width: 3\n  labels:\n    - only\n"
        "  poses: !!opencv-matrix\n    rows: 1\n    cols: 4\n    dt: d\n    data: [ 1., 2., 3., 4. ]\n"
        "  descriptors: !!opencv-matrix\n    rows: 1\n    cols: 3\n    dt: d\n    data: [ 1., 5., 2. ]\n";
    writeText(path, std::string(kHeader) + places);
    auto map = PlaceMap::load(path);
    EXPECT_FALSE(map->getSettings().has_value());
    EXPECT_EQ(map->size(), 1);
    EXPECT_EQ(map->label(0), "only");
    EXPECT_EQ(map->pose(0)->heading, 4.0);
    EXPECT_EQ(map->descriptor(0).at<double>(1), 5.0);
    // format 1 had no settings: a node of that name is an unknown key there
    writeText(path, std::string(kHeader) + "settings:\n  front_end:\n    kind: polar\n" + places);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {path.c_str(), "settings", "not a known key"},
                  "settings in a format 1 map");
    std::remove(path.c_str());
}

TEST(MapFiles, SettingsAreCheckedNamingTheFileAndTheKey) {
    const std::string path = tempPath("bad_settings.yml");
    std::string header = kHeader;
    header.replace(header.find("dpsym_map_format: 1"), 19, "dpsym_map_format: 2");
    const std::string places = "places:\n  count: 0\n  width: 0\n  labels: []\n";
    const auto load = [&](const std::string& settings) {
        writeText(path, header + "settings:\n" + settings + places);
        return PlaceMap::load(path);
    };
    // absent keys keep their defaults
    auto m = load("  front_end:\n    kind: panorama\n  pipeline:\n    symmetry:\n      threshold: 12.5\n");
    ASSERT_TRUE(m->getSettings().has_value());
    EXPECT_EQ(m->getSettings()->frontEnd.kind, dpsym::MapFrontEndKind::Panorama);
    EXPECT_EQ(m->getSettings()->frontEnd.width, 720);
    EXPECT_EQ(m->getSettings()->pipeline.symmetry.threshold, 12.5);
    EXPECT_EQ(m->getSettings()->pipeline.symmetry.maxRadius, dpsym::SymmetryParams().maxRadius);
    struct Bad {
        const char* settings;
        std::initializer_list<const char*> words;
    };
    const Bad bad[] = {
        {"  colour: red\n", {"settings.colour", "not a known key"}},
        {"  front_end:\n    kind: fisheye\n", {"settings.front_end.kind", "fisheye"}},
        {"  front_end:\n    kind: [polar]\n", {"settings.front_end.kind"}},
        {"  front_end:\n    widht: 360\n", {"settings.front_end.widht", "not a known key"}},
        {"  front_end:\n    width: wide\n", {"settings.front_end.width", "integer"}},
        {"  front_end:\n    inner: 1.5\n", {"settings.front_end.inner", "1.5"}},
        {"  front_end:\n    width: 0\n", {"settings.front_end.width", "0"}},
        {"  front_end:\n    kind: hyperbolic\n    height: 0\n", {"settings.front_end", "height", "hyperbolic"}},
        {"  front_end:\n    kind: omnidir\n    height: 40\n    min_elevation: 30\n", {"settings.front_end", "min_elevation", "30"}},
        {"  front_end:\n    hyperbolic:\n      a: -1\n", {"settings.front_end.hyperbolic.a", "-1"}},
        {"  front_end:\n    annulus:\n      inner_radius: 300\n", {"settings.front_end.annulus"}},
        {"  pipeline:\n    symmetry:\n      threshold: -4\n", {"settings.pipeline.symmetry.threshold", "-4"}},
        {"  pipeline:\n    symmetry:\n      treshold: 4\n", {"settings.pipeline.symmetry.treshold", "not a known key"}},
        {"  pipeline:\n    axes:\n      radius: 0\n", {"settings.pipeline.axes.radius", "0"}},
        {"  pipeline:\n    hysteresis:\n      low: 9\n      high: 2\n", {"settings.pipeline.hysteresis"}},
        {"  pipeline:\n    symmetry:\n      orientation: horizontal\n", {"settings.", "orientation"}},
        {"  pipeline: 3\n", {"settings.pipeline"}},
    };
    for (const Bad& b : bad) {
        std::vector<const char*> words = {path.c_str()};
        words.insert(words.end(), b.words.begin(), b.words.end());
        try {
            load(b.settings);
            ADD_FAILURE() << b.settings << ": loaded";
        } catch (const cv::Exception& e) {
            for (const char* w : words) EXPECT_NE(e.err.find(w), std::string::npos) << b.settings << ": " << e.err;
        }
    }
    writeText(path, header + "settings: 5\n" + places);
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsParseError, cv::Error::StsBadArg},
                  {path.c_str(), "settings"}, "settings that are not a map");
    std::remove(path.c_str());
}

TEST(MapFiles, SetSettingsValidates) {
    auto map = mapOf(1);
    dpsym::MapSettings s;
    s.pipeline.symmetry.threshold = -1;
    expectCvError([&] { map->setSettings(s); }, {cv::Error::StsOutOfRange, cv::Error::StsBadArg}, {"threshold"},
                  "a bad threshold");
    EXPECT_FALSE(map->getSettings().has_value());
    map->setSettings(someSettings());
    map->setSettings(std::nullopt);
    EXPECT_FALSE(map->getSettings().has_value());
}
