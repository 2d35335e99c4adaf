// Issue 14's "Found" list, C++ side: every example ends in a clear error (or
// the right answer), kept as a regression test. Parameter files are strict
// (detail/storage.hpp): unknown keys, foreign files, deep nesting, integers
// outside 32 bits, declared matrix sizes beyond their data, parse errors with
// the file and line; save validates and reports write errors; derived models
// and DPS costs that would overflow are refused.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/dpsym.hpp>

#include "test_util.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <fstream>
#include <string>

namespace {

using dpsym_test::expectCvError;

struct TempFile {
    std::string path;
    explicit TempFile(const std::string& name) : path(testing::TempDir() + name) {}
    ~TempFile() { std::remove(path.c_str()); }
    void write(const std::string& text) const { std::ofstream(path, std::ios::binary) << text; }
};

const std::string kTagged = "%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: \"SymmetryParams\"\nsymmetry:\n";

template <class P>
void expectLoadError(const std::string& name, const std::string& text, std::initializer_list<int> codes,
                     std::initializer_list<const char*> words) {
    TempFile f(name);
    f.write(text);
    P p;
    expectCvError([&] { dpsym::loadParams(f.path, p); }, codes, words, name + ": " + text.substr(0, 80));
}

// 50,000 levels of sequences (a 100 KB file) crashed every parser by recursion;
// the bytes are checked first, in YAML, JSON and XML and in YAML's block form.
TEST(StrictFiles, DeepNestingIsRefusedBeforeParsing) {
    const int n = 50000;
    const std::string open(n, '['), close(n, ']');
    std::string xmlOpen, xmlClose;
    for (int i = 0; i < n; ++i) xmlOpen += "<a>", xmlClose += "</a>";
    std::string block = "%YAML:1.0\n---\n";
    for (int i = 0; i < 2000; ++i) block += std::string(i, ' ') + "a:\n";
    std::string dashes = "%YAML:1.0\n---\nfoo:\n";
    for (int i = 0; i < 2000; ++i) dashes += "- ";
    dashes += "1\n";
    const std::pair<std::string, std::string> files[] = {
        {"deep.yml", "%YAML:1.0\n---\nfoo: " + open + close + "\n"},
        {"deep.json", "{\"foo\": " + open + close + "}\n"},
        {"deep.xml", "<?xml version=\"1.0\"?>\n<opencv_storage>" + xmlOpen + xmlClose + "</opencv_storage>\n"},
        {"block.yml", block},
        {"dashes.yml", dashes},
    };
    for (const auto& [name, text] : files) {
        expectLoadError<dpsym::SymmetryParams>(name, text, {cv::Error::StsParseError}, {"levels", "at most 64"});
        expectLoadError<dpsym::MotionDetectorParams>(name, text, {cv::Error::StsParseError}, {name.c_str()});
        expectLoadError<dpsym::OmniFrontEndParams>(name, text, {cv::Error::StsParseError}, {"levels"});
    }
    // the limit is in force: 64 levels read (and then refused for what they hold), 65 not
    const auto nested = [](int k) { return "{\"foo\": " + std::string(k - 1, '[') + std::string(k - 1, ']') + "}"; };
    expectLoadError<dpsym::SymmetryParams>("64.json", nested(64), {cv::Error::StsBadArg}, {"no dpsym"});
    expectLoadError<dpsym::SymmetryParams>("65.json", nested(65), {cv::Error::StsParseError}, {"65 levels"});
}

TEST(StrictFiles, NestingDepthCountsEveryForm) {
    size_t bad, indent;
    const auto nestingDepth = [&](const std::string& t, size_t& b) { return dpsym::detail::nestingDepth(t, b, indent); };
    EXPECT_EQ(nestingDepth("{\"a\": [1, {\"b\": [[2]]}]}", bad), 5);
    EXPECT_EQ(nestingDepth("%YAML:1.0\n---\na:\n   b:\n      c: [1, [2]]\n", bad), 5);
    EXPECT_EQ(nestingDepth("%YAML:1.0\na: \"[[[[\" # [[[[\nb: '{{'\n", bad), 1);  // strings and comments
    EXPECT_EQ(nestingDepth("<?xml version=\"1.0\"?>\n<r><a x=\"/>\"><b/><!-- <c> --></a></r>\n", bad), 2);
    EXPECT_EQ(bad, std::string::npos);
    EXPECT_EQ(indent, std::string::npos);
}

// Found by fuzz_params: a line left of the first key (an indented root) made
// OpenCV's YAML parser loop forever; refused before parsing, with its line.
TEST(StrictFiles, ALineLeftOfTheFirstKeyIsRefused) {
    expectLoadError<dpsym::HyperbolicMirror>("dedent.yml", "%YAML:1.0\n   a: 3\n. --\n    '0.",
                                             {cv::Error::StsParseError}, {"dedent.yml", "line 3 is indented less"});
    expectLoadError<dpsym::SymmetryParams>("marker.yml", "%YAML:1.0\n---m:0\n-x--\n2", {cv::Error::StsParseError},
                                           {"marker.yml", "line 2", "after a '---'"});
    TempFile f("indented.yml");  // an indented root that stays in its column still reads
    f.write("%YAML:1.0\n---\n  symmetry:\n     threshold: 5\n");
    dpsym::SymmetryParams p;
    dpsym::loadParams(f.path, p);
    EXPECT_EQ(p.threshold, 5.0);
}

// band: 4294967298 was read as 2 (OpenCV's parser wraps); every integer
// outside 32 bits is refused with its line and its key, in each format
// (the key was not named: one of the first fuzzing round's last three).
TEST(StrictFiles, IntegersOutside32BitsAreRefusedWithTheirLineAndKey) {
    expectLoadError<dpsym::SymmetryParams>("wrap.yml", kTagged + "   band: 4294967298\n", {cv::Error::StsParseError},
                                           {"line 6: key band: the integer 4294967298", "32-bit"});
    expectLoadError<dpsym::SymmetryParams>("wrap.json", "{\"symmetry\": {\"band\": -2147483649}}",
                                           {cv::Error::StsParseError}, {"line 1: key band: the integer -2147483649"});
    expectLoadError<dpsym::SymmetryParams>(
        "wrap.xml", "<?xml version=\"1.0\"?>\n<opencv_storage>\n<symmetry>\n<band>0x100000002</band></symmetry>"
                    "</opencv_storage>\n", {cv::Error::StsParseError}, {"line 4: key band: the integer 0x100000002"});
    expectLoadError<dpsym::SymmetryParams>("seq.yml", kTagged + "   band: [ 1,\n      4294967298 ]\n",
                                           {cv::Error::StsParseError}, {"line 7: the integer 4294967298"});
    TempFile f("edge.json");  // the 32-bit edges themselves are read (and validated)
    f.write("{\"symmetry\": {\"band\": 2147483647, \"threshold\": 1e300}}");
    dpsym::SymmetryParams p;
    dpsym::loadParams(f.path, p);
    EXPECT_EQ(p.band, 2147483647);
    EXPECT_EQ(p.threshold, 1e300);
}

// treshold was ignored; a file with no dpsym key loaded as defaults.
TEST(StrictFiles, UnknownKeysAndFilesOfNothingAreErrors) {
    expectLoadError<dpsym::SymmetryParams>("typo.yml", kTagged + "   treshold: 5\n", {cv::Error::StsBadArg},
                                           {"typo.yml", "symmetry.treshold is not a known key", "threshold, w1"});
    // nested nodes: the path of nodes is named
    TempFile f("nested.yml");
    dpsym::MotionDetectorParams d;
    dpsym::saveParams(f.path, d);
    std::ifstream in(f.path);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text.replace(text.find("   threshold:"), 13, "   threshhold:");
    expectLoadError<dpsym::MotionDetectorParams>("nested2.yml", text, {cv::Error::StsBadArg},
                                                 {"symmetry.threshhold is not a known key"});
    expectLoadError<dpsym::MotionDetectorParams>(
        "root.yml", "%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: \"MotionDetectorParams\"\nmotoin: {}\n",
        {cv::Error::StsBadArg}, {"motoin is not a known key"});
    for (const char* text : {"%YAML:1.0\n---\nfoo: 1\n", "{\"bar\": [1, 2]}", "%YAML:1.0\n---\n{}\n"})
        expectLoadError<dpsym::SymmetryParams>("nothing.yml", text, {cv::Error::StsBadArg},
                                               {"holds no dpsym SymmetryParams parameters"});
    expectLoadError<dpsym::PipelineParams>("nothing2.yml", "%YAML:1.0\n---\nfoo: 1\n", {cv::Error::StsBadArg},
                                           {"holds no dpsym PipelineParams parameters"});
    // the root of an untagged file from another program is read as it is (the
    // cv::omnidir calibration sample's output has keys of its own)
    TempFile g("omnidir.yml");
    g.write("%YAML:1.0\n---\ncalibration_time: \"today\"\nimage_width: 640\nxi: 1.5\n");
    dpsym::UnifiedModel u;
    dpsym::loadParams(g.path, u);
    EXPECT_EQ(u.xi, 1.5);
    // a mirror model's node holds its type and that model's keys only
    dpsym::OmniFrontEndParams fe;
    TempFile h("fe.yml");
    dpsym::saveParams(h.path, fe);
    dpsym::OmniFrontEndParams back;
    dpsym::loadParams(h.path, back);
    std::ifstream fin(h.path);
    std::string fetext((std::istreambuf_iterator<char>(fin)), {});
    const size_t at = fetext.find("type:");
    ASSERT_NE(at, std::string::npos);
    fetext.insert(at, "xii: 3\n      ");
    expectLoadError<dpsym::OmniFrontEndParams>("fe2.yml", fetext, {cv::Error::StsBadArg},
                                               {"frontend.model.xii is not a known key"});
}

// A 120-byte file declaring a 70000x70000 custom_mask (or a 100000x100000
// camera_matrix) allocated gigabytes before any check.
TEST(StrictFiles, DeclaredMatrixSizesAreCheckedBeforeAllocation) {
    expectLoadError<dpsym::SymmetryParams>(
        "mask.yml", kTagged + "   mask: custom\n   custom_mask: !!opencv-matrix\n      rows: 70000\n"
                              "      cols: 70000\n      dt: u\n      data: [ 1 ]\n",
        {cv::Error::StsBadSize}, {"custom_mask declares 70000x70000", "4900000000 numbers", "holds 1 numbers"});
    expectLoadError<dpsym::UnifiedModel>(
        "K.yml", "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 100000\n   cols: 100000\n   dt: d\n"
                 "   data: [ 1. ]\n", {cv::Error::StsBadSize}, {"camera_matrix must be 3x3, got 100000x100000"});
    expectLoadError<dpsym::UnifiedModel>(
        "D.yml", "%YAML:1.0\n---\ndistortion_coefficients: !!opencv-matrix\n   rows: 100000\n   cols: 1\n"
                 "   dt: d\n   data: [ 1. ]\n", {cv::Error::StsBadSize}, {"distortion_coefficients declares"});
    // the old 'nelems == m.total()*m.channels()' assertion: data shorter than declared
    expectLoadError<dpsym::UnifiedModel>(
        "short.yml", "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                     "   data: [ 1., 2. ]\n", {cv::Error::StsBadSize}, {"declares 3x3", "holds 2 numbers"});
    expectLoadError<dpsym::UnifiedModel>(
        "dt.yml", "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: zz\n"
                  "   data: [ 1., 2. ]\n", {cv::Error::StsBadArg}, {"element type dt 'zz'"});
    expectLoadError<dpsym::UnifiedModel>(
        "str.yml", "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 1\n   cols: 1\n   dt: d\n"
                   "   data: [ abc ]\n", {cv::Error::StsBadSize, cv::Error::StsBadArg}, {"camera_matrix"});
}

// 'parseValue', 'parseKey', 'buf' said nothing: the file, the line and OpenCV's reason.
TEST(StrictFiles, ParseErrorsNameTheFileAndLine) {
    expectLoadError<dpsym::SymmetryParams>("parse.yml", kTagged + "   threshold: [1,\n", {cv::Error::StsParseError},
                                           {"cannot read", "parse.yml", "line 6", "Missing , between the elements"});
    expectLoadError<dpsym::SymmetryParams>("parse.json", "{\"symmetry\": {\"band\": }}", {cv::Error::StsParseError},
                                           {"parse.json", "line 1"});
    expectLoadError<dpsym::SymmetryParams>("empty.yml", "", {cv::Error::StsParseError}, {"empty.yml", "is empty"});
    // found by fuzz_params: a key starting with ':' threw std::length_error out of OpenCV's YAML parser
    expectLoadError<dpsym::OmniFrontEndParams>(
        "colon.yml", "%YAML:1.0\n---\nfrontend:\n   image_width: 320\n   :image_height: 240\n",
        {cv::Error::StsParseError}, {"colon.yml", "OpenCV's parser failed", "basic_string"});
    expectLoadError<dpsym::SymmetryParams>("nul.yml", std::string("a: 1\0", 5), {cv::Error::StsParseError},
                                           {"NUL byte"});
    dpsym::SymmetryParams p;
    expectCvError([&] { dpsym::loadParams(testing::TempDir(), p); }, {cv::Error::StsError}, {"is a directory"}, "dir");
    expectCvError([&] { dpsym::loadParams(testing::TempDir() + "p.yml.gz", p); }, {cv::Error::StsBadArg},
                  {"compressed"}, "gz");
}

// Messages are printable ASCII whatever the file or path holds.
TEST(StrictFiles, MessagesArePrintableWhateverTheBytes) {
    TempFile f("bad\xff.yml");
    f.write(kTagged + "   threshold: \"\xfe\"\n");
    dpsym::SymmetryParams p;
    try {
        dpsym::loadParams(f.path, p);
        ADD_FAILURE() << "no exception";
    } catch (const cv::Exception& e) {
        EXPECT_NE(e.err.find("bad\\xff.yml"), std::string::npos) << e.err;
        EXPECT_NE(e.err.find("'\\xfe'"), std::string::npos) << e.err;
        for (char c : e.err) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << e.err;
    }
}

// save reported success on /dev/full and wrote invalid values that load refused.
TEST(StrictFiles, SaveValidatesAndReportsWriteErrors) {
    dpsym::SymmetryParams p;
    expectCvError([&] { dpsym::saveParams("/dev/full", p); }, {cv::Error::StsError},
                  {"cannot write /dev/full", "No space left"}, "/dev/full");
    expectCvError([&] { dpsym::saveParams(testing::TempDir() + "no/such/folder/p.yml", p); }, {cv::Error::StsError},
                  {"cannot open", "for writing"}, "missing folder");
    expectCvError([&] { dpsym::saveParams(std::string("a\0b.yml", 7), p); }, {cv::Error::StsBadArg}, {"NUL"}, "NUL");
    TempFile f("invalid.yml");
    p.threshold = -1;
    expectCvError([&] { dpsym::saveParams(f.path, p); }, cv::Error::StsBadArg, "threshold must be");
    std::ifstream in(f.path);
    EXPECT_FALSE(in.good()) << "nothing is written";
    // every format round-trips through the in-memory writer
    for (const char* ext : {".yml", ".yaml", ".json", ".xml", ".XML"}) {
        TempFile g(std::string("fmt") + ext);
        dpsym::MotionDetectorParams d, back;
        d.pipeline.symmetry.threshold = 42;
        d.motion.roiWidth = 11;
        dpsym::saveParams(g.path, d);
        dpsym::loadParams(g.path, back);
        EXPECT_EQ(back.pipeline.symmetry.threshold, 42) << ext;
        EXPECT_EQ(back.motion.roiWidth, 11) << ext;
    }
}

// HyperbolicMirror(a=1e200, b=1e200) gave a unified model of NaN K and xi.
TEST(Hardening, AHyperbolicMirrorWithoutAFiniteModelIsRefused) {
    dpsym::HyperbolicMirror h;
    h.a = 1e200;
    h.b = 1e200;
    expectCvError([&] { h.validate(); }, cv::Error::StsOutOfRange, "has no finite unified model");
    expectCvError([&] { dpsym::toUnified(h); }, cv::Error::StsOutOfRange, "has no finite unified model");
    h.a = 1e-200;
    h.b = 1e-200;
    expectCvError([&] { h.validate(); }, cv::Error::StsOutOfRange, "has no finite unified model");
    h.a = 1e100;  // large, but its model is finite
    h.b = 1e100;
    EXPECT_NO_THROW(dpsym::toUnified(h).validate());
}

// column_bearing(5, 4) returned 315.
TEST(Hardening, AColumnPastThePanoramaIsRefused) {
    EXPECT_EQ(dpsym::columnBearing(3.5, 4), 180.0);
    EXPECT_EQ(dpsym::columnBearing(-0.5, 4), -180.0);
    expectCvError([] { dpsym::columnBearing(5, 4); }, cv::Error::StsOutOfRange, "column must be in [-0.5, 3.5]");
    expectCvError([] { dpsym::columnBearing(-1, 4); }, cv::Error::StsOutOfRange, "got -1");
}

// Weights x threshold overflowing to +inf gave S = 0 where the scaled-down
// problem gives 2: refused, naming the remedy.
TEST(Hardening, CostsThatWouldOverflowAreRefused) {
    cv::Mat img(1, 9, CV_8UC1);
    for (int x = 0; x < 9; ++x) img.at<uchar>(0, x) = static_cast<uchar>(x * 20);
    dpsym::SymmetryParams big;
    big.w1 = big.w2 = big.w3 = 1e306;
    big.threshold = std::numeric_limits<double>::infinity();
    cv::Mat S;
    expectCvError([&] { dpsym::computeSymmetry(img, S, big); }, cv::Error::StsOutOfRange,
                  "scale the weights and the threshold down together");
    // below the bound: computed, and the same as the scaled-down problem
    // (a power of two scales every cost exactly, ties included)
    dpsym::SymmetryParams p, scaled;
    p.w1 = p.w2 = p.w3 = std::ldexp(1.0, 996);
    p.threshold = std::ldexp(310.0, 996);
    scaled.threshold = 310;
    cv::Mat S1, S2;
    dpsym::computeSymmetry(img, S1, p);
    dpsym::computeSymmetry(img, S2, scaled);
    EXPECT_EQ(cv::countNonZero(S1 != S2), 0);
    // float images: their own range counts, not the type's
    cv::Mat f;
    img.convertTo(f, CV_32F);
    EXPECT_NO_THROW(dpsym::computeSymmetry(f, S1, p));
}

// Found by fuzz_symmetry's comparison with the scalar kernel: a weight of -0
// (valid, >= 0) gave costs of -0 on some kernels and +0 on others. Every
// kernel now counts it as +0: the same bits as the weight +0, on every kernel.
TEST(Hardening, ANegativeZeroWeightIsZeroOnEveryKernel) {
    cv::RNG rng(77);
    cv::Mat img(2, 64, CV_32FC3);
    rng.fill(img, cv::RNG::UNIFORM, 0.0, 1.0);
    img.colRange(8, 64).setTo(cv::Scalar::all(0));
    dpsym::SymmetryParams plus, minus;
    plus.mask = minus.mask = dpsym::MaskType::None;
    plus.maxRadius = minus.maxRadius = 3;
    plus.border = minus.border = dpsym::Border::Wrap;
    plus.threshold = minus.threshold = 47;
    plus.w1 = minus.w1 = 2.5;
    plus.w3 = 0.0;
    minus.w3 = -0.0;
    for (const std::string& k : dpsym::availableKernels()) {
        SCOPED_TRACE("kernel " + k);
        cv::Mat S0, PL0, PR0, C0, S1, PL1, PR1, C1;
        {
            const dpsym_test::KernelEnv env(k);
            dpsym::computeSymmetry(img, S0, plus, PL0, PR0, C0);
            dpsym::computeSymmetry(img, S1, minus, PL1, PR1, C1);
        }
        EXPECT_EQ(cv::countNonZero(PL0 != PL1) + cv::countNonZero(PR0 != PR1), 0);
        ASSERT_TRUE(C0.isContinuous() && C1.isContinuous());
        EXPECT_EQ(std::memcmp(C0.data, C1.data, C0.total() * C0.elemSize()), 0) << "costs differ in their bits";
        int negativeZeros = 0;
        for (int i = 0; i < static_cast<int>(C1.total()); ++i)
            negativeZeros += std::signbit(C1.ptr<float>()[i]) ? 1 : 0;
        EXPECT_EQ(negativeZeros, 0);
    }
}

// A detector whose reference was 8 rows high accepted 16-row frames (and
// uint8 then uint16), reporting "motion" of the format alone.
TEST(Streams, ADetectorRefusesFramesOfAnotherSizeOrType) {
    dpsym::MotionDetectorParams p;
    p.motion.referenceFrames = 1;
    cv::Ptr<dpsym::MotionDetector> d = dpsym::MotionDetector::create(p);
    cv::Mat a(8, 64, CV_8UC1), b(16, 64, CV_8UC1), c(8, 64, CV_16UC1), e(8, 64, CV_8UC3);
    cv::randu(a, 0, 255);
    cv::randu(b, 0, 255);
    cv::randu(c, 0, 65535);
    cv::randu(e, 0, 255);
    EXPECT_TRUE(d->apply(a).isReference);
    expectCvError([&] { d->apply(b); }, {cv::Error::StsUnmatchedSizes}, {"frame is 64x16 CV_8UC1", "64x8 CV_8UC1",
                  "resetReference()"}, "rows");
    expectCvError([&] { d->apply(c); }, {cv::Error::StsUnmatchedSizes}, {"CV_16UC1", "CV_8UC1"}, "depth");
    expectCvError([&] { d->apply(e); }, {cv::Error::StsUnmatchedSizes}, {"CV_8UC3"}, "channels");
    expectCvError([&] { d->addReference(b); }, {cv::Error::StsUnmatchedSizes}, {"frame is 64x16"}, "addReference");
    EXPECT_EQ(d->getReferenceCount(), 1) << "a refused frame changes nothing";
    EXPECT_FALSE(d->apply(a).isReference);  // the stream goes on
    d->resetReference();  // a new stream may have another format
    EXPECT_TRUE(d->apply(b).isReference);
    EXPECT_FALSE(d->apply(b).isReference);
    expectCvError([&] { d->apply(a); }, {cv::Error::StsUnmatchedSizes}, {"frame is 64x8"}, "after reset");
    d->setParams(p);  // so do new parameters
    EXPECT_TRUE(d->apply(c).isReference);
    // a frame refused for what it is (not its stream) fixes no format
    cv::Ptr<dpsym::MotionDetector> f = dpsym::MotionDetector::create(p);
    cv::Mat bad(8, 64, CV_64FC1, cv::Scalar(1));
    EXPECT_THROW(f->apply(bad), cv::Exception);
    EXPECT_TRUE(f->apply(b).isReference);
}

// The pipeline compares nothing between frames: any frame is taken on its own.
TEST(Streams, APipelineTakesEachFrameOnItsOwn) {
    cv::Ptr<dpsym::SignaturePipeline> pipe = dpsym::SignaturePipeline::create();
    cv::Mat a(8, 64, CV_8UC1, cv::Scalar(3)), b(16, 32, CV_16UC1, cv::Scalar(9)), sa, sb;
    pipe->compute(a, sa);
    pipe->compute(b, sb);
    EXPECT_EQ(sa.cols, 64);
    EXPECT_EQ(sb.cols, 32);
}

// What a user is shown of an exception (the programs and the binding): dpsym's message alone; OpenCV's
// own errors by kind, message and function, never a source path or line.
TEST(MessageOf, DpsymsMessageAloneAndOpenCVsWithoutItsPath) {
    try {
        dpsym::detail::checkFinite(std::nan(""), "shift");
        FAIL() << "no exception";
    } catch (const cv::Exception& e) {
        EXPECT_EQ(dpsym::detail::messageOf(e), "shift must be a finite number, got nan");
    }
    const cv::Exception opencv(cv::Error::StsAssert, "!ssize.empty()", "remap",
                               "/build/opencv-4.6.0/modules/imgproc/src/imgwarp.cpp", 1724);
    EXPECT_EQ(dpsym::detail::messageOf(opencv), "OpenCV: Assertion failed (!ssize.empty()) in remap");
    const cv::Exception noFunc(cv::Error::StsNoMem, "Failed to allocate 16 bytes\n", "",
                               "/build/opencv-4.6.0/modules/core/src/alloc.cpp", 73);
    EXPECT_EQ(dpsym::detail::messageOf(noFunc), "OpenCV: Insufficient memory (Failed to allocate 16 bytes)");
    // a message of several lines (which cv::Exception rewrites with "> " before each) is one line
    const cv::Exception lines(cv::Error::StsBadArg, "first\nsecond", "f", "/usr/include/opencv4/x.hpp", 1);
    EXPECT_EQ(dpsym::detail::messageOf(lines), "OpenCV: Bad argument (first second) in f");
}

}  // namespace
