// The field tables (dpsym/params.hpp) and parameter files (detail/storage.hpp):
// every kind of field reads, writes and validates from its one declaration;
// files carry a type and format tag, are refused when written for something
// else, and files written before the tags still load.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/dpsym.hpp>

#include "test_util.hpp"

#include <cstdio>
#include <fstream>
#include <optional>
#include <string>

namespace {

using dpsym::FieldName;
using dpsym_test::expectCvError;
namespace accept = dpsym::accept;

enum class Colour { Red, Green };
constexpr std::pair<Colour, const char*> kColourNames[] = {{Colour::Red, "red"}, {Colour::Green, "green"}};

// One field of every kind the tables know.
struct AllKinds {
    double number = 1.5;
    int count = 3;
    bool flag = false;
    Colour colour = Colour::Red;
    cv::Point2d centre{1, 2};
    cv::Size size{4, 5};
    cv::Matx33d K = cv::Matx33d::eye();
    cv::Vec4d D{0, 0, 0, 0};
    cv::Mat mask;
    dpsym::AxesParams axes;
    std::optional<dpsym::MirrorRegion> region;

    static constexpr const char* kTypeName = "AllKinds";
    static constexpr const char* kNodeName = "all";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.number, "number", accept::atLeast(0).orInfinity(), "a double");
        v(s.count, "count", accept::between(1, 9), "an int");
        v(s.flag, "flag", "a bool");
        v(s.colour, "colour", kColourNames, "an enum");
        v(s.centre, dpsym::fieldName("centre", "cx", "cy"), accept::finite(), "a point, two keys");
        v(s.size, dpsym::fieldName("size", "width", "height"), accept::atLeast(1), "a size, two keys");
        v(s.K, dpsym::fieldName("K", "camera_matrix"), accept::finite(), "a 3x3 matrix under another key");
        v(s.D, "D", accept::anything(), "four numbers");
        v(s.mask, "mask", "a matrix, absent when empty");
        v(s.axes, "axes", "a nested table: a node");
        v(s.region, "region", "an optional node");
    }
    void validate() const { dpsym::validateFields(*this); }
    void read(const cv::FileNode& fn) { dpsym::readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { dpsym::writeFields(*this, fs); }
};

std::string writeToString(const AllKinds& a) { return dpsym_test::yamlNode("all", a); }

AllKinds readFromString(const std::string& text, AllKinds start = AllKinds()) {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    start.read(fs["all"]);
    return start;
}

struct TempFile {
    std::string path;
    explicit TempFile(const std::string& name) : path(testing::TempDir() + name) {}
    ~TempFile() { std::remove(path.c_str()); }
    void write(const std::string& text) const { std::ofstream(path) << text; }
};

TEST(FieldTable, EveryKindRoundTrips) {
    AllKinds a;
    a.number = 0.1;
    a.count = 7;
    a.flag = true;
    a.colour = Colour::Green;
    a.centre = {-3.25, 1e-3};
    a.size = {640, 480};
    a.K = cv::Matx33d(300, 0.5, 320, 0, 301, 240, 0, 0, 1);
    a.D = cv::Vec4d(-0.1, 0.01, 1e-4, -2e-4);
    a.mask = (cv::Mat_<uchar>(2, 2) << 1, 0, 0, 255);
    a.axes.radius = 4;
    a.axes.border = dpsym::StageBorder::Wrap;
    a.region = dpsym::MirrorRegion{{10, 20}, 5, 50};
    const std::string text = writeToString(a);
    for (const char* key : {"number:", "count:", "flag:", "colour: green", "cx:", "cy:", "width:", "height:",
                            "camera_matrix:", "D:", "mask:", "axes:", "region:"})
        EXPECT_NE(text.find(key), std::string::npos) << key << " in\n" << text;

    const AllKinds b = readFromString(text);
    EXPECT_EQ(b.number, a.number);
    EXPECT_EQ(b.count, a.count);
    EXPECT_EQ(b.flag, a.flag);
    EXPECT_EQ(b.colour, a.colour);
    EXPECT_EQ(b.centre, a.centre);
    EXPECT_EQ(b.size, a.size);
    EXPECT_EQ(b.K, a.K);
    EXPECT_EQ(b.D, a.D);
    EXPECT_EQ(cv::norm(b.mask, a.mask, cv::NORM_INF), 0);
    EXPECT_EQ(b.axes.radius, 4);
    EXPECT_EQ(b.axes.border, dpsym::StageBorder::Wrap);
    ASSERT_TRUE(b.region.has_value());
    EXPECT_EQ(b.region->outerRadius, 50);
}

TEST(FieldTable, AbsentKeysKeepTheirValuesAndEmptyOnesAreNotWritten) {
    const std::string text = writeToString(AllKinds());
    EXPECT_EQ(text.find("mask:"), std::string::npos);    // an empty matrix is no key
    EXPECT_EQ(text.find("region:"), std::string::npos);  // nor an absent optional
    AllKinds start;
    start.number = 42;
    start.region = dpsym::MirrorRegion{{1, 1}, 0, 9};
    const AllKinds b = readFromString("%YAML:1.0\n---\nall:\n   count: 2\n", start);
    EXPECT_EQ(b.count, 2);
    EXPECT_EQ(b.number, 42);
    ASSERT_TRUE(b.region.has_value());
    EXPECT_EQ(b.region->outerRadius, 9);
}

TEST(FieldTable, ValidateNamesTheFieldAndWhatItAccepts) {
    AllKinds a;
    a.number = -1;
    expectCvError([&] { a.validate(); }, cv::Error::StsBadArg, "number must be a number >= 0, got -1");
    a.number = std::numeric_limits<double>::infinity();  // orInfinity()
    EXPECT_NO_THROW(a.validate());
    a.count = 10;
    expectCvError([&] { a.validate(); }, cv::Error::StsOutOfRange, "count must be in [1, 9], got 10");
    a.count = 1;
    a.centre.y = std::nan("");
    expectCvError([&] { a.validate(); }, cv::Error::StsBadArg, "cy must be a finite number, got nan");
    a.centre.y = 0;
    a.size.height = 0;
    expectCvError([&] { a.validate(); }, cv::Error::StsOutOfRange, "height must be in [1, 2147483647], got 0");
    a.size.height = 1;
    a.K(0, 1) = std::numeric_limits<double>::infinity();
    expectCvError([&] { a.validate(); }, cv::Error::StsBadArg, "K[1] must be a finite number");
    a.K(0, 1) = 0;
    a.colour = static_cast<Colour>(7);
    expectCvError([&] { a.validate(); }, cv::Error::StsBadArg, "colour has the invalid value 7");
    a.colour = Colour::Red;
    a.axes.radius = 0;  // a nested table is validated too
    expectCvError([&] { a.validate(); }, cv::Error::StsOutOfRange, "radius must be in [1, 2147483647]");
    a.axes.radius = 1;
    a.region = dpsym::MirrorRegion{{1, 1}, 5, 2};  // and an optional one when present
    expectCvError([&] { a.validate(); }, cv::Error::StsBadArg, "outer_radius");
    a.region.reset();
    EXPECT_NO_THROW(a.validate());
}

TEST(FieldTable, WhenSkipsAFieldThatDoesNotApply) {
    dpsym::SymmetryParams p;
    p.mask = dpsym::MaskType::None;
    p.band = -5;  // only a band mask uses band
    EXPECT_NO_THROW(p.validate());
    p.mask = dpsym::MaskType::Band;
    expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "band must be in [0, 2147483647], got -5");
}

TEST(FieldTable, MatricesReadFromAnyLayoutOfTheirElementsAndRefuseOthers) {
    AllKinds b = readFromString("%YAML:1.0\n---\nall:\n   D: !!opencv-matrix\n      rows: 4\n      cols: 1\n"
                                "      dt: d\n      data: [ 1., 2., 3., 4. ]\n");
    EXPECT_EQ(b.D, cv::Vec4d(1, 2, 3, 4));
    expectCvError([] { readFromString("%YAML:1.0\n---\nall:\n   D: !!opencv-matrix\n      rows: 1\n      cols: 3\n"
                                      "      dt: d\n      data: [ 1., 2., 3. ]\n"); },
                  cv::Error::StsBadSize, "D must have 4 elements, got 3");
    expectCvError([] { readFromString("%YAML:1.0\n---\nall:\n   camera_matrix: !!opencv-matrix\n      rows: 2\n"
                                      "      cols: 2\n      dt: d\n      data: [ 1., 2., 3., 4. ]\n"); },
                  cv::Error::StsBadSize, "camera_matrix must be 3x3, got 2x2");
    // a number may be a 1x1 matrix, as cv::omnidir::calibrate writes xi
    b = readFromString("%YAML:1.0\n---\nall:\n   number: !!opencv-matrix\n      rows: 1\n      cols: 1\n"
                       "      dt: d\n      data: [ 2.5 ]\n");
    EXPECT_EQ(b.number, 2.5);
}

// ------------------------------------------------------------------ files

// Values of the wrong type are refused with the key named, never read as a
// default or a huge number (FileNode's operators would: "abc" >> double gives
// 1.8e308, "abc" >> int INT_MAX, 40.6 >> int 41).
TEST(FieldTable, ValuesOfTheWrongTypeAreRefusedNamingTheKey) {
    const auto doc = [](const std::string& body) { return "%YAML:1.0\n---\nall:\n   " + body + "\n"; };
    const std::pair<std::string, std::string> bad[] = {
        {"number: abc", "number must be a number, got the string 'abc'"},
        {"number: [1, 2]", "number must be a number, got a sequence"},
        {"number: \"12\"", "number must be a number, got the string '12'"},
        {"count: abc", "count must be an integer, got the string 'abc'"},
        {"count: 40.6", "count must be an integer in"},
        {"count: 1.0e12", "count must be an integer in"},
        {"flag: abc", "flag must be 0, 1, true or false, got the string 'abc'"},
        {"flag: 2", "flag must be 0, 1, true or false, got 2"},
        {"cx: abc", "cx must be a number"},
        {"width: 2.5", "width must be an integer in"},
        {"D: abc", "D must be a matrix"},
        {"mask: abc", "mask must be a matrix"},
    };
    for (const auto& [body, message] : bad)
        expectCvError([&] { readFromString(doc(body)); }, {cv::Error::StsBadArg}, {message.c_str()}, body);
    // what save() writes, and the integral and boolean spellings a person types, still read
    AllKinds a = readFromString(doc("number: 3\n   count: 7.0\n   flag: true"));
    EXPECT_EQ(a.number, 3.0);
    EXPECT_EQ(a.count, 7);
    EXPECT_TRUE(a.flag);
    EXPECT_FALSE(readFromString(doc("flag: FALSE"), a).flag);
    EXPECT_TRUE(readFromString(doc("flag: 1")).flag);
}

TEST(ParamsFile, IsTaggedWithItsTypeAndFormat) {
    TempFile f("tagged.yml");
    dpsym::SymmetryParams p;
    p.threshold = 7;
    dpsym::saveParams(f.path, p);
    cv::FileStorage fs(f.path, cv::FileStorage::READ);
    EXPECT_EQ(static_cast<int>(fs["dpsym_format"]), 1);
    EXPECT_EQ(static_cast<std::string>(fs["dpsym_params"]), "SymmetryParams");
    EXPECT_EQ(static_cast<double>(fs["symmetry"]["threshold"]), 7.0);
    dpsym::SymmetryParams q;
    dpsym::loadParams(f.path, q);
    EXPECT_EQ(q.threshold, 7.0);
}

TEST(ParamsFile, FilesWrittenBeforeTheTagsStillLoad) {
    TempFile f("legacy.yml");
    f.write("%YAML:1.0\n---\nsymmetry:\n   threshold: 12.\n   mask: sector\n");
    dpsym::SymmetryParams p;
    dpsym::loadParams(f.path, p);
    EXPECT_EQ(p.threshold, 12.0);
    EXPECT_EQ(p.mask, dpsym::MaskType::Sector);
    f.write("%YAML:1.0\n---\nthreshold: 13.\n");  // the fields at the root
    dpsym::loadParams(f.path, p);
    EXPECT_EQ(p.threshold, 13.0);
    f.write("%YAML:1.0\n---\nmotion:\n   roi_width: 9\n");
    dpsym::MotionParams m;
    dpsym::loadParams(f.path, m);
    EXPECT_EQ(m.roiWidth, 9);
}

TEST(ParamsFile, AFileWrittenForSomethingElseIsRefused) {
    TempFile f("other.yml");
    dpsym::MotionParams m;
    dpsym::saveParams(f.path, m);
    dpsym::SymmetryParams p;
    expectCvError([&] { dpsym::loadParams(f.path, p); }, {cv::Error::StsBadArg},
                  {"holds dpsym MotionParams parameters, not SymmetryParams", "no 'symmetry' node"}, "wrong type");
    dpsym::PipelineParams pipe;
    expectCvError([&] { dpsym::loadParams(f.path, pipe); }, {cv::Error::StsBadArg},
                  {"holds dpsym MotionParams parameters, not PipelineParams"}, "root-level type");
    // a pipeline's file serves each of its stages, and the detector's file the pipeline
    pipe.axes.radius = 5;
    dpsym::saveParams(f.path, pipe);
    dpsym::AxesParams axes;
    dpsym::loadParams(f.path, axes);
    EXPECT_EQ(axes.radius, 5);
    dpsym::MotionDetectorParams d;
    d.pipeline.hysteresis.low = 3;
    dpsym::saveParams(f.path, d);
    dpsym::PipelineParams fromDetector;
    dpsym::loadParams(f.path, fromDetector);
    EXPECT_EQ(fromDetector.hysteresis.low, 3.0);
}

TEST(ParamsFile, ANewerFormatAndUnreadablePathsAreErrors) {
    TempFile f("newer.yml");
    f.write("%YAML:1.0\n---\ndpsym_format: 2\nsymmetry:\n   threshold: 1.\n");
    dpsym::SymmetryParams p;
    expectCvError([&] { dpsym::loadParams(f.path, p); }, cv::Error::StsBadArg, "this dpsym reads format 1 to 1");
    expectCvError([&] { dpsym::loadParams(testing::TempDir() + "missing.yml", p); }, cv::Error::StsError,
                  "cannot open");
    expectCvError([&] { dpsym::loadParams(std::string("a\0b.yml", 7), p); }, cv::Error::StsBadArg,
                  "must not contain a NUL byte");
}

TEST(ParamsFile, LoadValidates) {
    TempFile f("invalid.yml");
    f.write("%YAML:1.0\n---\nhysteresis:\n   low: 9.\n   high: 3.\n");
    dpsym::HysteresisParams h;
    expectCvError([&] { dpsym::loadParams(f.path, h); }, cv::Error::StsBadArg, "low must be <= high");
}

// Every parameter struct of the library writes and reads back non-default
// values through its table.
template <class P>
void expectRoundTrip(const P& p, const std::string& name) {
    TempFile f(name + ".yml");
    dpsym::saveParams(f.path, p);
    P q;
    dpsym::loadParams(f.path, q);
    TempFile g(name + "2.yml");
    dpsym::saveParams(g.path, q);
    std::ifstream a(f.path), b(g.path);
    const std::string ta((std::istreambuf_iterator<char>(a)), {}), tb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(ta, tb) << name;
    P defaults;
    TempFile h(name + "3.yml");
    dpsym::saveParams(h.path, defaults);
    std::ifstream c(h.path);
    const std::string tc((std::istreambuf_iterator<char>(c)), {});
    EXPECT_NE(ta, tc) << name << ": the test values are the defaults";
}

TEST(ParamsFile, EveryLibraryStructRoundTrips) {
    dpsym::PipelineParams pipe;
    pipe.symmetry.threshold = 0.3;
    pipe.symmetry.mask = dpsym::MaskType::Custom;
    pipe.symmetry.maxRadius = 2;
    pipe.symmetry.customMask = cv::Mat::eye(3, 3, CV_8U);
    pipe.axes.radius = 2;
    pipe.hysteresis.binary = true;
    expectRoundTrip(pipe, "pipeline");
    dpsym::MotionDetectorParams det;
    det.motion.update = dpsym::ReferenceUpdate::Running;
    det.motion.updateRate = 0.3;
    expectRoundTrip(det, "detector");
    dpsym::OmniFrontEndParams fe;
    fe.model = dpsym::UnifiedModel{cv::Matx33d(210, 0.5, 322, 0, 205, 236, 0, 0, 1), cv::Vec4d(-0.1, 0.01, 0, 0), 0.9};
    fe.region = dpsym::MirrorRegion{{320, 240}, 20, 200};
    fe.panorama.rows = dpsym::RowMapping::Cylindrical;
    fe.panorama.flip = false;
    fe.preprocess.medianKsize = 5;
    expectRoundTrip(fe, "frontend");
    dpsym::HyperbolicMirror h;
    h.centre = {300.5, 200.25};
    expectRoundTrip(h, "hyperbolic");
    dpsym::PolarUnwrap polar;
    polar.innerRadius = 10;
    expectRoundTrip(polar, "polar");
}

}  // namespace
