// Unit tests of PipelineParams, SignaturePipeline and MotionDetector: the
// pipeline against the chain of independent references (reference_dps.hpp,
// reference_axes.hpp, reference_signature.hpp), the front-end hook with a
// test-only FrontEnd, the motion detector's reference bookkeeping, parameter
// files, a small synthetic panorama whose moving bar crosses the seam, and the
// detector's tracker option against a separately driven BearingTracker.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <dpsym/pipeline.hpp>

#include "reference_axes.hpp"
#include "reference_dps.hpp"
#include "reference_signature.hpp"
#include "signature_test_util.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace {

using dpsym::Border;
using dpsym::MotionDetector;
using dpsym::MotionDetectorParams;
using dpsym::PipelineParams;
using dpsym::ReferenceUpdate;
using dpsym::SignaturePipeline;
using dpsym::StageBorder;
using dpsym_test::Grid;
using dpsym_test::toRowMat;
using dpsym_test::toVec;
using dpsym_test::Vec;

// Small parameters so that the plain-loop DPS reference stays fast.
PipelineParams smallParams(Border border) {
  PipelineParams p;
  p.symmetry.threshold = 6;
  p.symmetry.mask = dpsym::MaskType::Band;
  p.symmetry.band = 1;
  p.symmetry.maxRadius = 6;
  p.symmetry.border = border;
  p.axes.radius = 1;
  p.hysteresis.low = 3;
  p.hysteresis.high = 6;
  return p;
}

struct RefChain {
  Grid S, N, H;
  Vec signature;
};

// The pipeline from the references only: DPS, row maxima, hysteresis, column sums.
RefChain refPipeline(const cv::Mat& pano, const PipelineParams& p) {
  cv::Mat S, PL, PR, cost;
  dpsym_test::refSymmetry(pano, p.symmetry, S, PL, PR, cost);
  RefChain r;
  r.S = dpsym_test::toGrid(S);
  const bool symWrap = p.symmetry.border == Border::Wrap;
  const bool axesWrap = p.axes.border == StageBorder::FollowSymmetry ? symWrap : p.axes.border == StageBorder::Wrap;
  const bool hystWrap =
      p.hysteresis.border == StageBorder::FollowSymmetry ? symWrap : p.hysteresis.border == StageBorder::Wrap;
  r.N = dpsym_test::refRowMaxima(r.S, p.axes.radius, axesWrap);
  r.H = dpsym_test::refHysteresis(r.N, p.hysteresis.low, p.hysteresis.high, hystWrap, p.hysteresis.binary);
  r.signature = dpsym_test::refSignature(r.H);
  return r;
}

cv::Mat randomPanorama(cv::RNG& rng, int rows, int cols, int type, int levels) {
  cv::Mat m(rows, cols, type);
  rng.fill(m, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(levels));
  return m;
}

// A test-only front end: mirrors the frame left-right and drops its first row.
class FlipFrontEnd : public dpsym::FrontEnd {
public:
  void apply(cv::InputArray frame, cv::OutputArray panorama) override {
    ++calls;
    cv::Mat f;
    cv::flip(frame, f, 1);
    f.rowRange(1, f.rows).copyTo(panorama);
  }
  int calls = 0;
};

// A front end that returns a fixed matrix, whatever the frame.
class FixedFrontEnd : public dpsym::FrontEnd {
public:
  explicit FixedFrontEnd(cv::Mat m) : m_(std::move(m)) {}
  void apply(cv::InputArray, cv::OutputArray panorama) override { m_.copyTo(panorama); }

private:
  cv::Mat m_;
};

// ------------------------------------------------------------ parameters

TEST(PipelineParams, DefaultsArePanoramaDefaults) {
  const PipelineParams p;
  EXPECT_EQ(p.symmetry.border, Border::Wrap);
  EXPECT_EQ(p.symmetry.orientation, dpsym::Orientation::Vertical);
  EXPECT_EQ(p.axes.border, StageBorder::FollowSymmetry);
  EXPECT_EQ(p.hysteresis.border, StageBorder::FollowSymmetry);
  EXPECT_EQ(p.axesBorder(), Border::Wrap);
  EXPECT_EQ(p.hysteresisBorder(), Border::Wrap);
  EXPECT_NO_THROW(p.validate());
  PipelineParams q;
  q.symmetry.border = Border::Clip;
  EXPECT_EQ(q.axesBorder(), Border::Clip);
  q.hysteresis.border = StageBorder::Wrap;
  EXPECT_EQ(q.hysteresisBorder(), Border::Wrap);
  EXPECT_EQ(q.axesBorder(), Border::Clip);
}

TEST(PipelineParams, ValidateNamesTheStage) {
  PipelineParams p;
  p.symmetry.orientation = dpsym::Orientation::Horizontal;
  dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {"orientation", "vertical"},
                            "horizontal orientation");
  p = PipelineParams();
  p.hysteresis.low = 9;
  p.hysteresis.high = 3;
  dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {"low"}, "low > high");
  p = PipelineParams();
  p.axes.radius = 0;
  dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {"radius"}, "radius 0");
  p = PipelineParams();
  p.symmetry.threshold = -1;
  dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {"threshold"}, "threshold");
  dpsym_test::expectCvError([&] { SignaturePipeline::create(p); }, dpsym_test::kValueErr, {"threshold"}, "create");
}

MotionDetectorParams nonDefaultParams() {
  MotionDetectorParams p;
  p.pipeline.symmetry.threshold = 12.5;
  p.pipeline.symmetry.band = 3;
  p.pipeline.symmetry.maxRadius = 20;
  p.pipeline.axes.radius = 4;
  p.pipeline.axes.border = StageBorder::Clip;
  p.pipeline.hysteresis.low = 2.5;
  p.pipeline.hysteresis.high = 7.25;
  p.pipeline.hysteresis.border = StageBorder::Wrap;
  p.pipeline.hysteresis.binary = true;
  p.motion.referenceFrames = 5;
  p.motion.update = ReferenceUpdate::Running;
  p.motion.updateRate = 0.125;
  p.motion.smoothing = 2;
  p.motion.roiWidth = 17;
  p.motion.error = dpsym::MotionError::ZScore;
  p.motion.varianceFloor = 2.5;
  p.motion.peaks = 3;
  p.motion.peakSeparation = 11;
  p.motion.tracker = true;
  p.motion.frameRate = 12.5;
  p.tracker.processNoise = 40;
  p.tracker.gate = 4.5;
  p.tracker.birthHits = 2;
  p.tracker.birthWindow = 4;
  p.tracker.maxMisses = 6;
  p.tracker.maxTracks = 7;
  return p;
}

void expectSame(const MotionDetectorParams& a, const MotionDetectorParams& b) {
  EXPECT_EQ(a.pipeline.symmetry.threshold, b.pipeline.symmetry.threshold);
  EXPECT_EQ(a.pipeline.symmetry.band, b.pipeline.symmetry.band);
  EXPECT_EQ(a.pipeline.symmetry.maxRadius, b.pipeline.symmetry.maxRadius);
  EXPECT_EQ(a.pipeline.symmetry.border, b.pipeline.symmetry.border);
  EXPECT_EQ(a.pipeline.axes.radius, b.pipeline.axes.radius);
  EXPECT_EQ(a.pipeline.axes.border, b.pipeline.axes.border);
  EXPECT_EQ(a.pipeline.hysteresis.low, b.pipeline.hysteresis.low);
  EXPECT_EQ(a.pipeline.hysteresis.high, b.pipeline.hysteresis.high);
  EXPECT_EQ(a.pipeline.hysteresis.border, b.pipeline.hysteresis.border);
  EXPECT_EQ(a.pipeline.hysteresis.binary, b.pipeline.hysteresis.binary);
  EXPECT_EQ(a.motion.referenceFrames, b.motion.referenceFrames);
  EXPECT_EQ(a.motion.update, b.motion.update);
  EXPECT_EQ(a.motion.updateRate, b.motion.updateRate);
  EXPECT_EQ(a.motion.smoothing, b.motion.smoothing);
  EXPECT_EQ(a.motion.roiWidth, b.motion.roiWidth);
  EXPECT_EQ(a.motion.error, b.motion.error);
  EXPECT_EQ(a.motion.varianceFloor, b.motion.varianceFloor);
  EXPECT_EQ(a.motion.peaks, b.motion.peaks);
  EXPECT_EQ(a.motion.peakSeparation, b.motion.peakSeparation);
  EXPECT_EQ(a.motion.tracker, b.motion.tracker);
  EXPECT_EQ(a.motion.frameRate, b.motion.frameRate);
  EXPECT_EQ(a.tracker.processNoise, b.tracker.processNoise);
  EXPECT_EQ(a.tracker.measurementNoise, b.tracker.measurementNoise);
  EXPECT_EQ(a.tracker.gate, b.tracker.gate);
  EXPECT_EQ(a.tracker.birthHits, b.tracker.birthHits);
  EXPECT_EQ(a.tracker.birthWindow, b.tracker.birthWindow);
  EXPECT_EQ(a.tracker.maxMisses, b.tracker.maxMisses);
  EXPECT_EQ(a.tracker.initialVelocityStd, b.tracker.initialVelocityStd);
  EXPECT_EQ(a.tracker.maxTracks, b.tracker.maxTracks);
}

TEST(PipelineParams, OneFileForEveryStage) {
  const MotionDetectorParams p = nonDefaultParams();
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  p.write(out);
  const std::string yaml = out.releaseAndGetString();
  SCOPED_TRACE(yaml);
  for (const char* node : {"symmetry:", "axes:", "hysteresis:", "motion:", "running", "error: zscore",
                           "variance_floor:", "peaks: 3", "peak_separation: 11", "tracker: 1", "frame_rate: 1.25",
                           "\ntracker:", "birth_window: 4", "max_tracks: 7"})
    EXPECT_NE(yaml.find(node), std::string::npos) << node;
  cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  MotionDetectorParams q;
  q.read(in.root());
  expectSame(p, q);
  // the same file read as pipeline parameters ignores the motion node
  PipelineParams pp;
  pp.read(in.root());
  MotionDetectorParams viaPipeline;
  viaPipeline.pipeline = pp;
  viaPipeline.motion = p.motion;
  viaPipeline.tracker = p.tracker;
  expectSame(p, viaPipeline);
  // and as tracker parameters, its "tracker" node
  dpsym::TrackerParams tp;
  tp.read(in.root()["tracker"]);
  EXPECT_EQ(tp.birthHits, 2);
  EXPECT_EQ(tp.gate, 4.5);
}

TEST(PipelineParams, AbsentNodesAndFieldsKeepTheirValues) {
  cv::FileStorage in("%YAML:1.0\naxes: { radius: 3 }\nmotion: { update: running }\n",
                     cv::FileStorage::READ | cv::FileStorage::MEMORY);
  MotionDetectorParams p;
  p.read(in.root());
  EXPECT_EQ(p.pipeline.symmetry.border, Border::Wrap);  // no symmetry node: the pipeline default
  EXPECT_EQ(p.pipeline.axes.radius, 3);
  EXPECT_EQ(p.pipeline.axes.border, StageBorder::FollowSymmetry);
  EXPECT_EQ(p.motion.update, ReferenceUpdate::Running);
  EXPECT_EQ(p.motion.referenceFrames, 1);
  EXPECT_EQ(p.motion.roiWidth, dpsym::MotionParams().roiWidth);
  EXPECT_EQ(p.motion.error, dpsym::MotionError::Paper);
  EXPECT_EQ(p.motion.varianceFloor, 1.0);
  EXPECT_EQ(p.motion.peaks, 1);
  EXPECT_EQ(p.motion.peakSeparation, 0);
  EXPECT_FALSE(p.motion.tracker);
  EXPECT_EQ(p.motion.frameRate, 15.0);
  EXPECT_EQ(p.tracker.gate, dpsym::TrackerParams().gate);  // no tracker node: the tracker defaults
  EXPECT_EQ(p.tracker.birthHits, dpsym::TrackerParams().birthHits);
  cv::FileStorage partial("%YAML:1.0\nmotion: { tracker: 1, frame_rate: 30 }\ntracker: { gate: 2.5 }\n",
                          cv::FileStorage::READ | cv::FileStorage::MEMORY);
  MotionDetectorParams t;
  t.read(partial.root());
  EXPECT_TRUE(t.motion.tracker);
  EXPECT_EQ(t.motion.frameRate, 30.0);
  EXPECT_EQ(t.motion.peaks, 1);
  EXPECT_EQ(t.tracker.gate, 2.5);
  EXPECT_EQ(t.tracker.maxMisses, dpsym::TrackerParams().maxMisses);
  cv::FileStorage badTracker("%YAML:1.0\ntracker: { birth_hits: 6 }\n",
                             cv::FileStorage::READ | cv::FileStorage::MEMORY);
  MotionDetectorParams bt;
  bt.read(badTracker.root());
  dpsym_test::expectCvError([&] { bt.validate(); }, dpsym_test::kValueErr, {"birth_hits", "birth_window"},
                            "tracker node validated");
  dpsym_test::expectCvError([&] { MotionDetector::create(bt); }, dpsym_test::kValueErr, {"birth_hits"},
                            "create validates the tracker");
  cv::FileStorage bad("%YAML:1.0\nmotion: { update: sometimes }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
  dpsym_test::expectCvError([&] { p.read(bad.root()); }, dpsym_test::kValueErr, {"update", "fixed", "running"},
                            "unknown update");
  cv::FileStorage badError("%YAML:1.0\nmotion: { error: squared }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
  dpsym_test::expectCvError([&] { p.read(badError.root()); }, dpsym_test::kValueErr,
                            {"error", "paper", "zscore", "signature_difference", "symmetry_difference"},
                            "unknown error");
  cv::FileStorage hand("%YAML:1.0\nmotion: { error: symmetry_difference, variance_floor: 0.5, peaks: 4 }\n",
                       cv::FileStorage::READ | cv::FileStorage::MEMORY);
  MotionDetectorParams h;
  h.read(hand.root());
  EXPECT_EQ(h.motion.error, dpsym::MotionError::SymmetryDifference);
  EXPECT_EQ(h.motion.varianceFloor, 0.5);
  EXPECT_EQ(h.motion.peaks, 4);
}

TEST(MotionParams, Validate) {
  auto expectBad = [](const std::function<void(dpsym::MotionParams&)>& set, const char* word) {
    dpsym::MotionParams p;
    set(p);
    dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {word}, word);
    MotionDetectorParams mp;
    mp.motion = p;
    dpsym_test::expectCvError([&] { MotionDetector::create(mp); }, dpsym_test::kValueErr, {word}, word);
  };
  expectBad([](dpsym::MotionParams& p) { p.referenceFrames = -1; }, "reference_frames");
  expectBad([](dpsym::MotionParams& p) { p.updateRate = 0; }, "update_rate");
  expectBad([](dpsym::MotionParams& p) { p.updateRate = 1.5; }, "update_rate");
  expectBad([](dpsym::MotionParams& p) { p.updateRate = std::nan(""); }, "update_rate");
  expectBad([](dpsym::MotionParams& p) { p.smoothing = -1; }, "smoothing");
  expectBad([](dpsym::MotionParams& p) { p.roiWidth = 0; }, "roi_width");
  expectBad([](dpsym::MotionParams& p) { p.varianceFloor = 0; }, "variance_floor");
  expectBad([](dpsym::MotionParams& p) { p.varianceFloor = -1; }, "variance_floor");
  expectBad([](dpsym::MotionParams& p) { p.varianceFloor = std::nan(""); }, "variance_floor");
  expectBad([](dpsym::MotionParams& p) { p.varianceFloor = INFINITY; }, "variance_floor");
  expectBad([](dpsym::MotionParams& p) { p.peaks = 0; }, "peaks");
  expectBad([](dpsym::MotionParams& p) { p.peakSeparation = -1; }, "peak_separation");
  expectBad([](dpsym::MotionParams& p) { p.error = static_cast<dpsym::MotionError>(9); }, "error");
  for (double rate : {0.0, -15.0, std::nan(""), double(INFINITY), 1e-320})  // 1e-320: 1 / rate overflows
    expectBad([rate](dpsym::MotionParams& p) { p.frameRate = rate; }, "frame_rate");
  {
    dpsym::MotionParams off;  // checked with the tracker off too
    off.frameRate = 0;
    dpsym_test::expectCvError([&] { off.validate(); }, dpsym_test::kValueErr, {"frame_rate", "> 0"}, "off");
  }
  EXPECT_NO_THROW(dpsym::MotionParams().validate());
}

// ------------------------------------------------------------ pipeline

TEST(SignaturePipeline, MatchesTheChainOfReferences) {
  cv::RNG rng(41);
  int run = 0, nonzero = 0;
  for (Border border : {Border::Clip, Border::Wrap})
    for (int type : {CV_8UC1, CV_8UC3})
      for (bool binary : {false, true})
        for (int i = 0; i < 3; ++i, ++run) {
          PipelineParams p = smallParams(border);
          p.hysteresis.binary = binary;
          if (i == 2) p.axes.border = border == Border::Wrap ? StageBorder::Clip : StageBorder::Wrap;
          const int rows = rng.uniform(2, 7), cols = rng.uniform(8, 36);  // in this order
          const cv::Mat pano = randomPanorama(rng, rows, cols, type, 4);
          SCOPED_TRACE("run " + std::to_string(run));
          const RefChain ref = refPipeline(pano, p);

          cv::Mat s, S, N, H, P;
          SignaturePipeline::create(p)->compute(pano, s, S, N, H, P);
          EXPECT_EQ(dpsym_test::compareGrid(S, CV_16UC1, ref.S, "S"), 0);
          EXPECT_EQ(dpsym_test::compareGrid(N, CV_16UC1, ref.N, "N"), 0);
          EXPECT_EQ(dpsym_test::compareGrid(H, binary ? CV_8UC1 : CV_16UC1, ref.H, "H"), 0);
          ASSERT_EQ(s.type(), CV_64FC1);
          ASSERT_EQ(s.rows, 1);
          EXPECT_EQ(toVec(s), ref.signature);
          EXPECT_EQ(cv::norm(P, pano, cv::NORM_INF), 0.0);  // no front end: the panorama is the frame
          nonzero += cv::countNonZero(s) > 0;

          // the one-shot function and the signature-only call agree
          cv::Mat s1, s2;
          dpsym::panoramaSignature(pano, s1, p);
          SignaturePipeline::create(p)->compute(pano, s2);
          EXPECT_EQ(toVec(s1), ref.signature);
          EXPECT_EQ(toVec(s2), ref.signature);
        }
  EXPECT_GE(nonzero, run / 2) << "the random panoramas should give non-trivial signatures";
}

// One pipeline keeps its images between frames (detail::PipelineWork): a
// stream of frames of changing sizes, channels and parameters (borders,
// binary hysteresis, the axes' own border, by setParams) through one object gives
// the chain of references for every frame, and the outputs it returned
// before stay as they were (they are copies, not the kept images).
TEST(SignaturePipeline, OneObjectOverFramesOfChangingSizesGivesTheReferences) {
  cv::RNG rng(43);
  auto pipe = SignaturePipeline::create(smallParams(Border::Clip));
  std::vector<cv::Mat> earlierS;
  std::vector<Grid> earlierRef;
  for (int i = 0; i < 16; ++i) {
    SCOPED_TRACE(i);
    PipelineParams p = smallParams(i % 4 < 2 ? Border::Clip : Border::Wrap);
    p.hysteresis.binary = i % 3 == 0;
    if (i >= 10) p.axes.border = i % 4 < 2 ? StageBorder::Wrap : StageBorder::Clip;
    pipe->setParams(p);
    // sizes repeat now and then (the kept images are reused) and change (they are made again)
    const int rows = i % 5 == 4 ? 4 : rng.uniform(2, 7), cols = i % 5 == 4 ? 20 : rng.uniform(8, 36);
    const cv::Mat pano = randomPanorama(rng, rows, cols, i % 2 ? CV_8UC3 : CV_8UC1, 4);
    const RefChain ref = refPipeline(pano, p);
    cv::Mat s, S, N, H;
    pipe->compute(pano, s, S, N, H);
    EXPECT_EQ(dpsym_test::compareGrid(S, CV_16UC1, ref.S, "S"), 0);
    EXPECT_EQ(dpsym_test::compareGrid(N, CV_16UC1, ref.N, "N"), 0);
    EXPECT_EQ(dpsym_test::compareGrid(H, p.hysteresis.binary ? CV_8UC1 : CV_16UC1, ref.H, "H"), 0);
    EXPECT_EQ(toVec(s), ref.signature);
    earlierS.push_back(S);
    earlierRef.push_back(ref.S);
  }
  for (size_t i = 0; i < earlierS.size(); ++i)
    EXPECT_EQ(dpsym_test::compareGrid(earlierS[i], CV_16UC1, earlierRef[i], "S"), 0) << i;
}

TEST(SignaturePipeline, FrontEndIsAppliedFirst) {
  cv::RNG rng(42);
  const cv::Mat frame = randomPanorama(rng, 6, 30, CV_8UC1, 4);
  const PipelineParams p = smallParams(Border::Wrap);
  const cv::Ptr<FlipFrontEnd> fe = cv::makePtr<FlipFrontEnd>();
  cv::Ptr<SignaturePipeline> pipeline = SignaturePipeline::create(p, fe);
  EXPECT_EQ(pipeline->getFrontEnd(), fe);
  cv::Mat s, S, P;
  pipeline->compute(frame, s, S, cv::noArray(), cv::noArray(), P);
  EXPECT_EQ(fe->calls, 1);

  cv::Mat expectedPano;
  cv::flip(frame, expectedPano, 1);
  expectedPano = expectedPano.rowRange(1, expectedPano.rows);
  ASSERT_EQ(P.size(), expectedPano.size());
  EXPECT_EQ(cv::norm(P, expectedPano, cv::NORM_INF), 0.0);
  const RefChain ref = refPipeline(expectedPano, p);
  EXPECT_EQ(toVec(s), ref.signature);
  EXPECT_EQ(dpsym_test::compareGrid(S, CV_16UC1, ref.S, "S"), 0);

  // without the front end the same frame gives the unflipped signature
  pipeline->setFrontEnd(cv::Ptr<dpsym::FrontEnd>());
  pipeline->compute(frame, s);
  EXPECT_EQ(toVec(s), refPipeline(frame, p).signature);
  EXPECT_EQ(fe->calls, 1);
}

TEST(SignaturePipeline, BadFrontEndOutputIsReported) {
  const cv::Mat frame(4, 10, CV_8UC1, cv::Scalar(1));
  auto run = [&](const cv::Mat& out) {
    return [&frame, out] {
      cv::Mat s;
      SignaturePipeline::create(PipelineParams(), cv::makePtr<FixedFrontEnd>(out))->compute(frame, s);
    };
  };
  dpsym_test::expectCvError(run(cv::Mat()), dpsym_test::kStateErr, {"front end", "empty"}, "empty panorama");
  dpsym_test::expectCvError(run(cv::Mat(4, 10, CV_64FC1, cv::Scalar(0))), dpsym_test::kFormatErr,
                            {"panorama", "front end"}, "CV_64F panorama");
}

TEST(SignaturePipeline, InvalidFrames) {
  cv::Ptr<SignaturePipeline> pipeline = SignaturePipeline::create();
  auto run = [&](const cv::Mat& f) {
    return [pipeline, f] {
      cv::Mat s;
      pipeline->compute(f, s);
    };
  };
  dpsym_test::expectCvError(run(cv::Mat()), dpsym_test::kValueErr, {"frame", "empty"}, "empty");
  dpsym_test::expectCvError(run(cv::Mat(4, 10, CV_8UC2, cv::Scalar::all(0))), dpsym_test::kFormatErr, {"frame"},
                            "2 channels");
  dpsym_test::expectCvError(run(cv::Mat(4, 10, CV_64FC1, cv::Scalar(0))), dpsym_test::kFormatErr, {"frame"},
                            "CV_64F");
}

// Low-resolution panoramas: S = PL + PR <= 2 min(max_radius, floor(W/2))
// under wrap, so hysteresis.high above that leaves the axes signature zero on
// every panorama; the pipeline says so, naming both parameters and the size.
TEST(SignaturePipeline, HysteresisHighBeyondTheReachIsAnError) {
  cv::Mat pano(12, 10, CV_8UC1);
  cv::randu(pano, 0, 256);
  PipelineParams p;  // max_radius 64, high 16, wrap: at 10 columns every radius is at most 5, S at most 10
  cv::Mat s;
  dpsym_test::expectCvError([&] { dpsym::panoramaSignature(pano, s, p); }, {cv::Error::StsOutOfRange},
                            {"hysteresis.high 16", "2 * 5 = 10", "10x12", "max_radius 64", "wrap"}, "wrap, 10 columns");
  p.symmetry.border = dpsym::Border::Clip;  // clip: floor((10-1)/2) = 4
  dpsym_test::expectCvError([&] { dpsym::panoramaSignature(pano, s, p); }, {cv::Error::StsOutOfRange},
                            {"hysteresis.high 16", "2 * 4 = 8", "clip"}, "clip, 10 columns");
  p.symmetry.border = dpsym::Border::Wrap;
  p.symmetry.maxRadius = 7;  // at 40 columns: radius 7, S <= 14 < 16
  const cv::Mat wide = cv::repeat(pano, 1, 4);
  dpsym_test::expectCvError([&] { dpsym::panoramaSignature(wide, s, p); }, {cv::Error::StsOutOfRange},
                            {"hysteresis.high 16", "2 * 7 = 14", "max_radius 7"}, "max_radius 7");
  // At the reach exactly (16 = 2 * 8) it runs, and so do the soft signatures, which do not use H.
  p.symmetry.maxRadius = 8;
  EXPECT_NO_THROW(dpsym::panoramaSignature(wide, s, p));
  p.symmetry.maxRadius = 7;
  p.signature.kind = dpsym::SignatureKind::Symmetry;
  EXPECT_NO_THROW(dpsym::panoramaSignature(wide, s, p));
  p.signature.kind = dpsym::SignatureKind::Axes;
  p.hysteresis.low = 4;
  p.hysteresis.high = 14;
  EXPECT_NO_THROW(dpsym::panoramaSignature(wide, s, p));
  cv::Ptr<SignaturePipeline> pipeline = SignaturePipeline::create(PipelineParams{});  // and the Algorithm
  dpsym_test::expectCvError([&] { pipeline->compute(pano, s); }, {cv::Error::StsOutOfRange},
                            {"hysteresis.high 16", "10x12"}, "SignaturePipeline");
}

TEST(SignaturePipeline, ParamsAndFileStorage) {
  const MotionDetectorParams mp = nonDefaultParams();
  cv::Ptr<SignaturePipeline> a = SignaturePipeline::create(mp.pipeline);
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  a->write(out);
  const std::string yaml = out.releaseAndGetString();
  SCOPED_TRACE(yaml);
  cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  cv::Ptr<SignaturePipeline> b = SignaturePipeline::create();
  b->read(in.root());
  MotionDetectorParams got;
  got.pipeline = b->getParams();
  got.motion = mp.motion;
  got.tracker = mp.tracker;
  expectSame(mp, got);
  // a rejected setParams keeps the previous parameters
  PipelineParams bad = mp.pipeline;
  bad.hysteresis.low = 100;
  EXPECT_THROW(b->setParams(bad), cv::Exception);
  EXPECT_EQ(b->getParams().hysteresis.low, mp.pipeline.hysteresis.low);
}

// ------------------------------------------------------------ motion detector

MotionDetectorParams smallMotion(int referenceFrames) {
  MotionDetectorParams p;
  p.pipeline = smallParams(Border::Wrap);
  p.motion.referenceFrames = referenceFrames;
  p.motion.roiWidth = 5;
  return p;
}

TEST(MotionDetector, FirstFramesFormTheReference) {
  cv::RNG rng(43);
  const MotionDetectorParams p = smallMotion(3);
  cv::Ptr<MotionDetector> det = MotionDetector::create(p);
  EXPECT_EQ(det->getReferenceCount(), 0);
  EXPECT_TRUE(det->getReference().empty());
  std::vector<Vec> refs;
  for (int i = 0; i < 3; ++i) {
    const cv::Mat f = randomPanorama(rng, 5, 24, CV_8UC1, 4);
    const dpsym::MotionResult r = det->apply(f);
    refs.push_back(refPipeline(f, p.pipeline).signature);
    EXPECT_TRUE(r.isReference);
    EXPECT_EQ(toVec(r.signature), refs.back());
    EXPECT_TRUE(r.error.empty());
    EXPECT_FALSE(r.roi.valid());
    EXPECT_EQ(det->getReferenceCount(), i + 1);
    EXPECT_EQ(toVec(det->getReference()), dpsym_test::refMean(refs));
  }
  for (int i = 0; i < 4; ++i) {
    const cv::Mat f = randomPanorama(rng, 5, 24, CV_8UC1, 4);
    const dpsym::MotionResult r = det->apply(f);
    const Vec s = refPipeline(f, p.pipeline).signature;
    const Vec e = dpsym_test::refError(dpsym_test::refMean(refs), s);
    ASSERT_FALSE(r.isReference);
    EXPECT_EQ(toVec(r.signature), s);
    EXPECT_EQ(toVec(r.error), e);
    EXPECT_EQ(toVec(r.score), e);
    const int c = dpsym_test::refArgmax(e);
    EXPECT_EQ(r.roi.center, c);
    EXPECT_EQ(r.roi.width, 5);
    EXPECT_EQ(r.roi.start, dpsym_test::refRoiStart(c, 5, 24));
    EXPECT_EQ(r.roi.bearing, dpsym_test::refBearing(c, 24));
    EXPECT_EQ(r.roi.error, e[c]);
    EXPECT_EQ(det->getReferenceCount(), 3);  // fixed: the reference does not change
    EXPECT_EQ(toVec(det->getReference()), dpsym_test::refMean(refs));
  }
  // reset: the next three frames form a new reference
  det->resetReference();
  EXPECT_EQ(det->getReferenceCount(), 0);
  EXPECT_TRUE(det->apply(randomPanorama(rng, 5, 24, CV_8UC1, 4)).isReference);
}

TEST(MotionDetector, ExplicitReferenceFrames) {
  cv::RNG rng(44);
  const MotionDetectorParams p = smallMotion(0);
  cv::Ptr<MotionDetector> det = MotionDetector::create(p);
  const cv::Mat f0 = randomPanorama(rng, 5, 20, CV_8UC1, 4), f1 = randomPanorama(rng, 5, 20, CV_8UC1, 4);
  dpsym_test::expectCvError([&] { det->apply(f0); }, dpsym_test::kStateErr, {"reference is empty", "reference_frames"},
                            "empty reference");
  det->addReference(f0);
  const Vec extra = refPipeline(f1, p.pipeline).signature;
  det->addReferenceSignature(toRowMat(extra));
  EXPECT_EQ(det->getReferenceCount(), 2);
  const Vec mean = dpsym_test::refMean({refPipeline(f0, p.pipeline).signature, extra});
  EXPECT_EQ(toVec(det->getReference()), mean);
  const cv::Mat f2 = randomPanorama(rng, 5, 20, CV_8UC1, 4);
  const dpsym::MotionResult r = det->apply(f2);
  EXPECT_FALSE(r.isReference);
  EXPECT_EQ(toVec(r.error), dpsym_test::refError(mean, refPipeline(f2, p.pipeline).signature));
  // explicit frames count towards reference_frames: with n = 1 and one
  // explicit frame, the first apply() is compared at once
  cv::Ptr<MotionDetector> det1 = MotionDetector::create(smallMotion(1));
  det1->addReference(f0);
  EXPECT_FALSE(det1->apply(f2).isReference);
}

TEST(MotionDetector, RunningMeanAndSmoothing) {
  cv::RNG rng(45);
  MotionDetectorParams p = smallMotion(1);
  p.motion.update = ReferenceUpdate::Running;
  p.motion.updateRate = 0.25;
  p.motion.smoothing = 2;
  cv::Ptr<MotionDetector> det = MotionDetector::create(p);
  const cv::Mat f0 = randomPanorama(rng, 5, 21, CV_8UC1, 4);
  det->apply(f0);
  Vec ref = refPipeline(f0, p.pipeline).signature;
  for (int i = 0; i < 4; ++i) {
    const cv::Mat f = randomPanorama(rng, 5, 21, CV_8UC1, 4);
    const Vec s = refPipeline(f, p.pipeline).signature;
    const dpsym::MotionResult r = det->apply(f);
    const Vec e = dpsym_test::refError(ref, s);
    const Vec got = toVec(r.error);
    ASSERT_EQ(got.size(), e.size());
    for (size_t x = 0; x < e.size(); ++x) EXPECT_NEAR(got[x], e[x], 1e-9 * (1 + e[x])) << x;
    const Vec score = dpsym_test::refSmooth(e, 2);
    const Vec gotScore = toVec(r.score);
    for (size_t x = 0; x < e.size(); ++x) EXPECT_NEAR(gotScore[x], score[x], 1e-9 * (1 + score[x])) << x;
    // ties in the smoothed error are unlikely after blending; the centre is an argmax of it
    EXPECT_NEAR(score[r.roi.center], score[dpsym_test::refArgmax(score)], 1e-9 * (1 + score[r.roi.center]));
    for (size_t x = 0; x < ref.size(); ++x) ref[x] = 0.75 * ref[x] + 0.25 * s[x];
    const Vec now = toVec(det->getReference());
    for (size_t x = 0; x < ref.size(); ++x) EXPECT_NEAR(now[x], ref[x], 1e-9 * (1 + ref[x])) << x;
  }
}

TEST(MotionDetector, SizeMismatchAndRoiWidth) {
  cv::RNG rng(46);
  cv::Ptr<MotionDetector> det = MotionDetector::create(smallMotion(1));
  det->apply(randomPanorama(rng, 5, 20, CV_8UC1, 4));
  // one stream (issue 14): another width or height is refused, naming both
  dpsym_test::expectCvError([&] { det->apply(randomPanorama(rng, 5, 21, CV_8UC1, 4)); }, {cv::Error::StsUnmatchedSizes},
                            {"frame is 21x5", "20x5"}, "other width");
  dpsym_test::expectCvError([&] { det->apply(randomPanorama(rng, 7, 20, CV_8UC1, 4)); }, {cv::Error::StsUnmatchedSizes},
                            {"frame is 20x7", "20x5"}, "other height");
  EXPECT_FALSE(det->apply(randomPanorama(rng, 5, 20, CV_8UC1, 4)).isReference);
  MotionDetectorParams p = smallMotion(1);
  p.motion.roiWidth = 30;
  cv::Ptr<MotionDetector> wide = MotionDetector::create(p);
  wide->apply(randomPanorama(rng, 5, 20, CV_8UC1, 4));
  dpsym_test::expectCvError([&] { wide->apply(randomPanorama(rng, 5, 20, CV_8UC1, 4)); }, dpsym_test::kValueErr,
                            {"roi_width", "20"}, "ROI wider than the panorama");
}

TEST(MotionDetector, ParamsPipelineAndFileStorage) {
  cv::RNG rng(47);
  cv::Ptr<MotionDetector> det = MotionDetector::create(smallMotion(1));
  det->apply(randomPanorama(rng, 5, 20, CV_8UC1, 4));
  EXPECT_EQ(det->getReferenceCount(), 1);
  // new parameters empty the reference
  det->setParams(nonDefaultParams());
  EXPECT_EQ(det->getReferenceCount(), 0);
  expectSame(det->getParams(), nonDefaultParams());
  // the detector's parameters go through setParams
  MotionDetectorParams dp = det->getParams();
  dp.pipeline.axes.radius = 9;
  det->setParams(dp);
  EXPECT_EQ(det->getParams().pipeline.axes.radius, 9);

  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  det->write(out);
  const std::string yaml = out.releaseAndGetString();
  SCOPED_TRACE(yaml);
  cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  cv::Ptr<MotionDetector> det2 = MotionDetector::create();
  det2->read(in.root());
  expectSame(det2->getParams(), det->getParams());
  EXPECT_EQ(det2->getParams().pipeline.axes.radius, 9);
  // a front end given to the detector reaches its pipeline
  const cv::Ptr<FlipFrontEnd> fe = cv::makePtr<FlipFrontEnd>();
  cv::Ptr<MotionDetector> det3 = MotionDetector::create(smallMotion(1), fe);
  det3->apply(randomPanorama(rng, 5, 20, CV_8UC1, 4));
  EXPECT_EQ(fe->calls, 1);
  EXPECT_EQ(det3->getPipeline()->getFrontEnd(), fe);
}

TEST(MotionDetector, GetPipelineIsACopy) {
  cv::RNG rng(48);
  const cv::Ptr<FlipFrontEnd> fe = cv::makePtr<FlipFrontEnd>();
  cv::Ptr<MotionDetector> det = MotionDetector::create(smallMotion(1), fe);
  cv::Ptr<MotionDetector> twin = MotionDetector::create(smallMotion(1), cv::makePtr<FlipFrontEnd>());
  const cv::Mat first = randomPanorama(rng, 6, 20, CV_8UC1, 8);
  det->apply(first);
  twin->apply(first);
  // the copy has the detector's parameters and front end ...
  cv::Ptr<SignaturePipeline> pipeline = det->getPipeline();
  MotionDetectorParams viaCopy = det->getParams();
  viaCopy.pipeline = pipeline->getParams();
  expectSame(viaCopy, det->getParams());
  EXPECT_EQ(pipeline->getFrontEnd(), fe);
  // ... but changing it changes neither the detector's parameters nor its
  // results, and the reference (from the old parameters) stays consistent
  PipelineParams pp = pipeline->getParams();
  pp.axes.radius = 9;
  pp.hysteresis.binary = true;
  pipeline->setParams(pp);
  EXPECT_EQ(pipeline->getParams().axes.radius, 9);
  EXPECT_EQ(det->getParams().pipeline.axes.radius, 1);
  EXPECT_FALSE(det->getParams().pipeline.hysteresis.binary);
  EXPECT_EQ(det->getReferenceCount(), 1);
  EXPECT_NE(det->getPipeline(), pipeline);
  for (int i = 0; i < 3; ++i) {
    const cv::Mat frame = randomPanorama(rng, 6, 20, CV_8UC1, 8);
    const dpsym::MotionResult a = det->apply(frame), b = twin->apply(frame);
    EXPECT_EQ(toVec(a.signature), toVec(b.signature)) << i;
    EXPECT_EQ(toVec(a.error), toVec(b.error)) << i;
    EXPECT_EQ(a.roi.center, b.roi.center) << i;
  }
}

// ------------------------------------------------------------ error options and several ROIs

MotionDetectorParams optionParams(dpsym::MotionError error, int referenceFrames) {
  MotionDetectorParams p = smallMotion(referenceFrames);
  p.motion.error = error;
  return p;
}

void expectNear(const Vec& got, const Vec& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t x = 0; x < want.size(); ++x) EXPECT_NEAR(got[x], want[x], 1e-9 * (1 + std::abs(want[x]))) << what << " " << x;
}

TEST(MotionOptions, DefaultIsThePaperWithOneRoi) {
  cv::RNG rng(70);
  cv::Ptr<MotionDetector> det = MotionDetector::create(smallMotion(1));
  EXPECT_EQ(det->getParams().motion.error, dpsym::MotionError::Paper);
  const cv::Mat f0 = randomPanorama(rng, 5, 24, CV_8UC1, 4);
  EXPECT_TRUE(det->apply(f0).rois.empty());
  for (int i = 0; i < 3; ++i) {
    const cv::Mat f = randomPanorama(rng, 5, 24, CV_8UC1, 4);
    const dpsym::MotionResult r = det->apply(f);
    EXPECT_EQ(toVec(r.error), dpsym_test::refError(refPipeline(f0, smallMotion(1).pipeline).signature,
                                                  refPipeline(f, smallMotion(1).pipeline).signature));
    ASSERT_EQ(r.rois.size(), 1u);
    EXPECT_EQ(r.rois[0].center, r.roi.center);
    EXPECT_EQ(r.rois[0].start, r.roi.start);
    EXPECT_EQ(r.rois[0].error, r.roi.error);
    EXPECT_EQ(r.rois[0].extentStart, r.roi.extentStart);
    EXPECT_EQ(r.rois[0].extentEnd, r.roi.extentEnd);
  }
}

TEST(MotionOptions, ZScoreWithAFixedReference) {
  cv::RNG rng(71);
  for (double floor : {1.0, 40.0}) {
    MotionDetectorParams p = optionParams(dpsym::MotionError::ZScore, 3);
    p.motion.varianceFloor = floor;
    cv::Ptr<MotionDetector> det = MotionDetector::create(p);
    std::vector<Vec> refs;
    for (int i = 0; i < 3; ++i) {
      const cv::Mat f = randomPanorama(rng, 5, 24, CV_8UC1, 4);
      ASSERT_TRUE(det->apply(f).isReference);
      refs.push_back(refPipeline(f, p.pipeline).signature);
    }
    // the population variance (two-pass) and the z-score, from the contract
    const Vec mean = dpsym_test::refMean(refs);
    Vec var(mean.size(), 0.0);
    for (const Vec& s : refs)
      for (size_t x = 0; x < mean.size(); ++x) var[x] += (s[x] - mean[x]) * (s[x] - mean[x]) / 3;
    for (int i = 0; i < 3; ++i) {
      const cv::Mat f = randomPanorama(rng, 5, 24, CV_8UC1, 4);
      const Vec s = refPipeline(f, p.pipeline).signature;
      const dpsym::MotionResult r = det->apply(f);
      Vec want(s.size());
      for (size_t x = 0; x < s.size(); ++x) want[x] = (mean[x] - s[x]) * (mean[x] - s[x]) / std::max(var[x], floor);
      expectNear(toVec(r.error), want, "zscore");
      EXPECT_EQ(toVec(r.score), toVec(r.error));
    }
  }
  // one reference frame: variance 0, so with the floor 1 the z-score is the paper's error, bit for bit
  cv::Ptr<MotionDetector> z = MotionDetector::create(optionParams(dpsym::MotionError::ZScore, 1));
  cv::Ptr<MotionDetector> paper = MotionDetector::create(smallMotion(1));
  for (int i = 0; i < 4; ++i) {
    const cv::Mat f = randomPanorama(rng, 5, 24, CV_8UC1, 4);
    const dpsym::MotionResult a = z->apply(f), b = paper->apply(f);
    EXPECT_EQ(toVec(a.error), toVec(b.error));
    EXPECT_EQ(a.roi.center, b.roi.center);
  }
}

TEST(MotionOptions, ZScoreWithARunningReferenceAndSmoothing) {
  cv::RNG rng(72);
  MotionDetectorParams p = optionParams(dpsym::MotionError::ZScore, 2);
  p.motion.update = ReferenceUpdate::Running;
  p.motion.updateRate = 0.25;
  p.motion.smoothing = 1;
  p.motion.varianceFloor = 3;
  cv::Ptr<MotionDetector> det = MotionDetector::create(p);
  std::vector<Vec> refs;
  for (int i = 0; i < 2; ++i) {
    const cv::Mat f = randomPanorama(rng, 5, 21, CV_8UC1, 4);
    det->apply(f);
    refs.push_back(refPipeline(f, p.pipeline).signature);
  }
  Vec mean = dpsym_test::refMean(refs), var(mean.size());
  for (size_t x = 0; x < mean.size(); ++x) var[x] = (refs[0][x] - refs[1][x]) * (refs[0][x] - refs[1][x]) / 4;
  for (int i = 0; i < 5; ++i) {
    const cv::Mat f = randomPanorama(rng, 5, 21, CV_8UC1, 4);
    const Vec s = refPipeline(f, p.pipeline).signature;
    const dpsym::MotionResult r = det->apply(f);
    Vec want(s.size());
    for (size_t x = 0; x < s.size(); ++x) want[x] = (mean[x] - s[x]) * (mean[x] - s[x]) / std::max(var[x], 3.0);
    expectNear(toVec(r.error), want, "running zscore " + std::to_string(i));
    expectNear(toVec(r.score), dpsym_test::refSmooth(want, 1), "smoothed");
    // then the reference and its variance take the frame (the variance with the mean before)
    for (size_t x = 0; x < s.size(); ++x) {
      const double d = s[x] - mean[x];
      var[x] = 0.75 * (var[x] + 0.25 * d * d);
      mean[x] = 0.75 * mean[x] + 0.25 * s[x];
    }
  }
}

TEST(MotionOptions, SignatureDifferenceOverSeveralFrames) {
  cv::RNG rng(73);
  for (ReferenceUpdate update : {ReferenceUpdate::Fixed, ReferenceUpdate::Running}) {
    MotionDetectorParams p = optionParams(dpsym::MotionError::SignatureDifference, 2);
    p.motion.update = update;
    cv::Ptr<MotionDetector> det = MotionDetector::create(p);
    Vec prev;
    for (int i = 0; i < 2; ++i) {
      const cv::Mat f = randomPanorama(rng, 5, 24, CV_8UC1, 4);
      ASSERT_TRUE(det->apply(f).isReference);
      prev = refPipeline(f, p.pipeline).signature;  // the last reference frame is the first previous
    }
    for (int i = 0; i < 5; ++i) {
      const cv::Mat f = randomPanorama(rng, 5, 24, CV_8UC1, 4);
      const Vec s = refPipeline(f, p.pipeline).signature;
      const dpsym::MotionResult r = det->apply(f);
      const Vec want = dpsym_test::refError(prev, s);
      EXPECT_GT(*std::max_element(want.begin(), want.end()), 0.0);
      EXPECT_EQ(toVec(r.error), want) << i;
      prev = s;
    }
    // an explicit reference signature becomes the previous one; reset forgets it
    Vec extra(24);
    for (double& x : extra) x = rng.uniform(0, 100);
    det->addReferenceSignature(toRowMat(extra));
    const cv::Mat f = randomPanorama(rng, 5, 24, CV_8UC1, 4);
    EXPECT_EQ(toVec(det->apply(f).error), dpsym_test::refError(extra, refPipeline(f, p.pipeline).signature));
    det->resetReference();
    const cv::Mat g = randomPanorama(rng, 5, 24, CV_8UC1, 4), h = randomPanorama(rng, 5, 24, CV_8UC1, 4);
    EXPECT_TRUE(det->apply(g).isReference);
    EXPECT_TRUE(det->apply(h).isReference);
    const cv::Mat k = randomPanorama(rng, 5, 24, CV_8UC1, 4);
    EXPECT_EQ(toVec(det->apply(k).error),
              dpsym_test::refError(refPipeline(h, p.pipeline).signature, refPipeline(k, p.pipeline).signature));
  }
}

// sum over rows of |S_t - S_prev|, plain loops
Vec refSymmetryDifference(const Grid& prev, const Grid& cur) {
  Vec e(cur.at(0).size(), 0.0);
  for (size_t y = 0; y < cur.size(); ++y)
    for (size_t x = 0; x < e.size(); ++x) e[x] += std::abs(cur[y][x] - prev[y][x]);
  return e;
}

TEST(MotionOptions, SymmetryDifferenceOverSeveralFrames) {
  cv::RNG rng(74);
  MotionDetectorParams p = optionParams(dpsym::MotionError::SymmetryDifference, 1);
  p.motion.smoothing = 1;
  cv::Ptr<MotionDetector> det = MotionDetector::create(p);
  const cv::Mat f0 = randomPanorama(rng, 6, 24, CV_8UC1, 5);
  cv::Mat S;
  ASSERT_TRUE(det->apply(f0, S).isReference);
  Grid prev = refPipeline(f0, p.pipeline).S;
  EXPECT_EQ(dpsym_test::toGrid(S), prev);  // the symmetry output still reaches the caller
  for (int i = 0; i < 4; ++i) {
    const cv::Mat f = randomPanorama(rng, 6, 24, CV_8UC1, 5);
    const Grid cur = refPipeline(f, p.pipeline).S;
    const dpsym::MotionResult r = det->apply(f, S);
    EXPECT_EQ(dpsym_test::toGrid(S), cur);
    const Vec want = refSymmetryDifference(prev, cur);
    EXPECT_GT(*std::max_element(want.begin(), want.end()), 0.0);  // the frames differ
    EXPECT_EQ(toVec(r.error), want) << i;
    expectNear(toVec(r.score), dpsym_test::refSmooth(want, 1), "smoothed");
    EXPECT_EQ(r.roi.center, dpsym_test::refArgmax(toVec(r.score)));
    prev = cur;
  }
  // the frames must keep their height; a failed frame leaves the detector as it was
  dpsym_test::expectCvError([&] { det->apply(randomPanorama(rng, 7, 24, CV_8UC1, 5)); }, {cv::Error::StsUnmatchedSizes},
                            {"frame is 24x7", "24x6"}, "other height");
  const cv::Mat f = randomPanorama(rng, 6, 24, CV_8UC1, 5);
  EXPECT_EQ(toVec(det->apply(f).error), refSymmetryDifference(prev, refPipeline(f, p.pipeline).S));
  // addReference(frame) gives a previous image; a reference of signatures only does not
  cv::Ptr<MotionDetector> sigOnly = MotionDetector::create(optionParams(dpsym::MotionError::SymmetryDifference, 0));
  sigOnly->addReferenceSignature(toRowMat(Vec(24, 1.0)));
  dpsym_test::expectCvError([&] { sigOnly->apply(f); }, dpsym_test::kStateErr, {"symmetry_difference", "add_reference"},
                            "no previous image");
  sigOnly->addReference(f0);
  EXPECT_EQ(toVec(sigOnly->apply(f).error),
            refSymmetryDifference(refPipeline(f0, p.pipeline).S, refPipeline(f, p.pipeline).S));
  // setParams forgets the previous frame (and the reference)
  sigOnly->setParams(optionParams(dpsym::MotionError::SymmetryDifference, 0));
  sigOnly->addReferenceSignature(toRowMat(Vec(24, 1.0)));
  dpsym_test::expectCvError([&] { sigOnly->apply(f); }, dpsym_test::kStateErr, {"symmetry_difference"},
                            "forgotten by setParams");
}

TEST(MotionOptions, SeveralRois) {
  cv::RNG rng(75);
  MotionDetectorParams p = smallMotion(1);
  p.motion.peaks = 3;
  p.motion.roiWidth = 4;
  p.motion.smoothing = 1;
  cv::Ptr<MotionDetector> det = MotionDetector::create(p);
  det->apply(randomPanorama(rng, 5, 30, CV_8UC1, 4));
  for (int i = 0; i < 5; ++i) {
    const dpsym::MotionResult r = det->apply(randomPanorama(rng, 5, 30, CV_8UC1, 4));
    const std::vector<dpsym::MotionRoi> want = dpsym::motionRois(r.score, 4, 3, 4);
    ASSERT_EQ(r.rois.size(), want.size());
    ASSERT_GE(r.rois.size(), 1u);
    for (size_t j = 0; j < want.size(); ++j) {
      EXPECT_EQ(r.rois[j].center, want[j].center);
      EXPECT_EQ(r.rois[j].extentStart, want[j].extentStart);
      EXPECT_EQ(r.rois[j].extentEnd, want[j].extentEnd);
      for (size_t k = 0; k < j; ++k) {
        const int d = std::abs(r.rois[j].center - r.rois[k].center);
        EXPECT_GE(std::min(d, 30 - d), 4);  // peak_separation 0: roi_width
      }
    }
    EXPECT_EQ(r.rois[0].center, r.roi.center);
    EXPECT_EQ(r.rois[0].error, r.roi.error);
  }
}

// ------------------------------------------------------------ a small scene

// An equalised 360-degree panorama (one column per degree): blurred noise
// texture and vertical bars of width 15 at the given columns (wrapping).
cv::Mat scene(const std::vector<int>& bars, uint64_t seed) {
  const int H = 60, W = 360;
  cv::RNG rng(seed);
  cv::Mat noise(H, W, CV_32F);
  rng.fill(noise, cv::RNG::NORMAL, 0, 25);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.0);
  cv::Mat img = noise * 2 + 128;
  const float values[] = {20, 245, 40, 220};
  for (size_t i = 0; i < bars.size(); ++i)
    for (int x = bars[i] - 7; x <= bars[i] + 7; ++x) img(cv::Rect((x + W) % W, 4, 1, H - 8)).setTo(values[i % 4]);
  cv::Mat out;
  img.convertTo(out, CV_8U);
  cv::equalizeHist(out, out);
  return out;
}

double angleDiff(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

TEST(Scene, BarAxesAndABarMovingAcrossTheSeam) {
  const std::vector<int> bars = {60, 150, 240, 350};
  cv::Ptr<MotionDetector> det = MotionDetector::create();  // the defaults: a panorama
  cv::Mat N;
  const dpsym::MotionResult first = det->apply(scene(bars, 1), cv::noArray(), N);
  ASSERT_TRUE(first.isReference);
  // the signature peaks within 2 columns of each bar's axis
  const Vec s = toVec(first.signature);
  for (int b : bars) {
    double best = 0, far = 0;
    for (int d = -2; d <= 2; ++d) best = std::max(best, s[(b + d) % 360]);
    for (int d = 12; d <= 40; ++d) far = std::max({far, s[(b + d) % 360], s[(b - d + 360) % 360]});
    EXPECT_GT(best, 2 * far) << "bar at " << b;
    std::printf("bar %d: peak %.0f, largest 12..40 columns away %.0f\n", b, best, far);
    // and the axes image has maxima there in most rows
    int rows = 0;
    for (int y = 8; y < 52; ++y) {
      bool hit = false;
      for (int d = -2; d <= 2; ++d) hit = hit || N.at<ushort>(y, (b + d) % 360) > 0;
      rows += hit;
    }
    EXPECT_GE(rows, 40) << "bar at " << b;
  }

  // the bar at 350 moves across the seam to 8
  const dpsym::MotionResult moved = det->apply(scene({60, 150, 240, 8}, 1));
  ASSERT_FALSE(moved.isReference);
  const double from = dpsym::columnBearing(350, 360), to = dpsym::columnBearing(8, 360);
  const double err = std::min(angleDiff(moved.roi.bearing, from), angleDiff(moved.roi.bearing, to));
  EXPECT_LE(err, 3.0) << "ROI centre " << moved.roi.center << " bearing " << moved.roi.bearing;
  std::printf("scene: ROI centre %d, bearing %.1f (bar from %.1f to %.1f)\n", moved.roi.center, moved.roi.bearing,
              from, to);
}

// ------------------------------------------------------------ the tracker option

void expectSameTracks(const std::vector<dpsym::BearingTrack>& got, const std::vector<dpsym::BearingTrack>& want,
                      const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE(what + " track " + std::to_string(i));
    EXPECT_EQ(got[i].id, want[i].id);
    EXPECT_EQ(got[i].bearing, want[i].bearing);  // bit for bit: the same filter, fed the same
    EXPECT_EQ(got[i].velocity, want[i].velocity);
    EXPECT_EQ(got[i].bearingStd, want[i].bearingStd);
    EXPECT_EQ(got[i].velocityStd, want[i].velocityStd);
    EXPECT_EQ(got[i].age, want[i].age);
    EXPECT_EQ(got[i].hits, want[i].hits);
    EXPECT_EQ(got[i].misses, want[i].misses);
    EXPECT_EQ(got[i].confirmed, want[i].confirmed);
    EXPECT_EQ(got[i].score, want[i].score);
  }
}

void expectSameResult(const dpsym::MotionResult& a, const dpsym::MotionResult& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.isReference, b.isReference);
  EXPECT_EQ(toVec(a.signature), toVec(b.signature));
  EXPECT_EQ(a.error.empty(), b.error.empty());
  if (!a.error.empty()) {
    EXPECT_EQ(toVec(a.error), toVec(b.error));
    EXPECT_EQ(toVec(a.score), toVec(b.score));
  }
  ASSERT_EQ(a.rois.size(), b.rois.size());
  for (size_t j = 0; j < a.rois.size(); ++j) {
    EXPECT_EQ(a.rois[j].center, b.rois[j].center);
    EXPECT_EQ(a.rois[j].bearing, b.rois[j].bearing);
    EXPECT_EQ(a.rois[j].error, b.rois[j].error);
    EXPECT_EQ(a.rois[j].extentStart, b.rois[j].extentStart);
    EXPECT_EQ(a.rois[j].extentEnd, b.rois[j].extentEnd);
  }
  EXPECT_EQ(a.roi.center, b.roi.center);
}

std::vector<dpsym::BearingMeasurement> measurementsOf(const dpsym::MotionResult& r) {
  std::vector<dpsym::BearingMeasurement> m;
  for (const dpsym::MotionRoi& roi : r.rois) m.push_back({roi.bearing, roi.error});
  return m;
}

// The bar of the scene at column x_t = 330 + 4 t (wrapping): 4 degrees per
// frame, across the seam at t = 8.
int barColumn(int t) { return (330 + 4 * t) % 360; }

TEST(MotionTracker, TracksAreThoseOfASeparateTrackerFedTheRois) {
  MotionDetectorParams on;  // the defaults: a panorama
  on.motion.referenceFrames = 2;
  on.motion.error = dpsym::MotionError::SignatureDifference;  // the change since the last frame
  on.motion.peaks = 2;
  on.motion.peakSeparation = 20;
  on.motion.tracker = true;
  on.motion.frameRate = 10;
  on.tracker.birthHits = 2;
  on.tracker.birthWindow = 3;
  MotionDetectorParams off = on;
  off.motion.tracker = false;
  cv::Ptr<MotionDetector> withTracker = MotionDetector::create(on), without = MotionDetector::create(off);
  cv::Ptr<dpsym::BearingTracker> separate = dpsym::BearingTracker::create(on.tracker);
  const std::vector<int> still = {60, 150, 240};
  bool followed = false;
  for (int t = 0; t < 16; ++t) {
    std::vector<int> bars = still;
    bars.push_back(barColumn(t));
    const cv::Mat frame = scene(bars, 1);
    const dpsym::MotionResult a = withTracker->apply(frame), b = without->apply(frame);
    const std::string what = "frame " + std::to_string(t);
    expectSameResult(a, b, what);  // the tracker changes nothing else
    EXPECT_TRUE(b.tracks.empty()) << what;
    if (t < 2) {
      EXPECT_TRUE(a.isReference);
      EXPECT_TRUE(a.tracks.empty()) << what;  // a reference frame does not reach the tracker
      continue;
    }
    ASSERT_FALSE(a.isReference);
    ASSERT_EQ(a.rois.size(), 2u);
    const std::vector<dpsym::BearingTrack> want = separate->update(measurementsOf(b), 0.1);
    expectSameTracks(a.tracks, want, what);
    // and the tracker follows the bar (its centre column's bearing)
    const double bar = dpsym::columnBearing(barColumn(t), 360);
    for (const dpsym::BearingTrack& tr : a.tracks)
      if (tr.confirmed && angleDiff(tr.bearing, bar) <= 6.0 && t >= 6) followed = true;
    std::printf("frame %d: bar %.1f, rois %.1f %.1f, tracks", t, bar, a.rois[0].bearing, a.rois[1].bearing);
    for (const dpsym::BearingTrack& tr : a.tracks)
      std::printf(" [%d%s %.1f deg %.1f deg/s]", tr.id, tr.confirmed ? "" : "?", tr.bearing, tr.velocity);
    std::printf("\n");
  }
  EXPECT_TRUE(followed) << "no confirmed track near the moving bar";
  // the detector's tracker is its own: the separate one is where the detector's is
  expectSameTracks(withTracker->apply(scene({60, 150, 240, barColumn(16)}, 1)).tracks,
                   separate->update(measurementsOf(without->apply(scene({60, 150, 240, barColumn(16)}, 1))), 0.1),
                   "frame 16");
}

TEST(MotionTracker, OffByDefaultAndEveryOptionUnchanged) {
  EXPECT_FALSE(dpsym::MotionParams().tracker);
  EXPECT_EQ(dpsym::MotionParams().frameRate, 15.0);
  cv::RNG rng(90);
  for (dpsym::MotionError error : {dpsym::MotionError::Paper, dpsym::MotionError::ZScore,
                                   dpsym::MotionError::SignatureDifference, dpsym::MotionError::SymmetryDifference}) {
    MotionDetectorParams off = optionParams(error, 2);
    off.motion.peaks = 3;
    off.motion.smoothing = 1;
    off.motion.update = ReferenceUpdate::Running;
    MotionDetectorParams on = off;
    on.motion.tracker = true;
    on.motion.frameRate = 25;
    cv::Ptr<MotionDetector> a = MotionDetector::create(on), b = MotionDetector::create(off);
    cv::Ptr<dpsym::BearingTracker> separate = dpsym::BearingTracker::create();
    for (int i = 0; i < 6; ++i) {
      const cv::Mat f = randomPanorama(rng, 5, 30, CV_8UC1, 4);
      const dpsym::MotionResult ra = a->apply(f), rb = b->apply(f);
      expectSameResult(ra, rb, "frame " + std::to_string(i));
      EXPECT_TRUE(rb.tracks.empty());
      if (!ra.isReference) expectSameTracks(ra.tracks, separate->update(measurementsOf(rb), 1.0 / 25), "random");
      EXPECT_EQ(toVec(a->getReference()), toVec(b->getReference()));
    }
  }
}

TEST(MotionTracker, ResetReferenceAndSetParamsResetTheTracker) {
  cv::RNG rng(91);
  MotionDetectorParams p = smallMotion(1);
  p.motion.tracker = true;
  p.motion.peaks = 2;
  cv::Ptr<MotionDetector> det = MotionDetector::create(p);
  std::vector<cv::Mat> fs;
  for (int i = 0; i < 5; ++i) fs.push_back(randomPanorama(rng, 5, 24, CV_8UC1, 4));
  det->apply(fs[0]);
  std::vector<dpsym::BearingTrack> last;
  for (int i = 1; i < 5; ++i) last = det->apply(fs[i]).tracks;
  ASSERT_FALSE(last.empty());
  EXPECT_GT(last.back().id, 2);  // two measurements a frame: ids beyond the first frame's
  // resetReference: the reference and the tracks go; the ids start from 1
  det->resetReference();
  EXPECT_TRUE(det->apply(fs[0]).tracks.empty());  // a reference frame again
  cv::Ptr<dpsym::BearingTracker> fresh = dpsym::BearingTracker::create(p.tracker);
  cv::Ptr<MotionDetector> twin = MotionDetector::create(p);
  twin->apply(fs[0]);
  for (int i = 1; i < 5; ++i) {
    const dpsym::MotionResult r = det->apply(fs[i]), w = twin->apply(fs[i]);
    const std::vector<dpsym::BearingTrack> want = fresh->update(measurementsOf(r), 1.0 / 15);
    expectSameTracks(r.tracks, want, "after reset " + std::to_string(i));
    expectSameTracks(r.tracks, w.tracks, "as a new detector " + std::to_string(i));
  }
  EXPECT_EQ(det->apply(fs[1]).tracks.front().id, 1);
  // setParams: new tracker parameters (birth_hits 1: confirmed at birth) and no tracks
  MotionDetectorParams q = p;
  q.tracker.birthHits = 1;
  q.motion.frameRate = 5;
  det->setParams(q);
  EXPECT_EQ(det->getParams().tracker.birthHits, 1);
  EXPECT_EQ(det->getParams().motion.frameRate, 5.0);
  EXPECT_TRUE(det->apply(fs[0]).isReference);
  const dpsym::MotionResult r = det->apply(fs[1]);
  ASSERT_EQ(r.tracks.size(), r.rois.size());
  for (size_t j = 0; j < r.tracks.size(); ++j) {
    EXPECT_EQ(r.tracks[j].id, static_cast<int>(j) + 1);
    EXPECT_TRUE(r.tracks[j].confirmed);
    EXPECT_EQ(r.tracks[j].age, 1);
  }
  cv::Ptr<dpsym::BearingTracker> byHand = dpsym::BearingTracker::create(q.tracker);
  byHand->update(measurementsOf(r), 0.2);
  const dpsym::MotionResult r2 = det->apply(fs[2]);
  expectSameTracks(r2.tracks, byHand->update(measurementsOf(r2), 0.2), "dt 1/5");
  // a bad tracker parameter is refused and changes nothing
  MotionDetectorParams bad = q;
  bad.tracker.gate = -1;
  dpsym_test::expectCvError([&] { det->setParams(bad); }, dpsym_test::kValueErr, {"gate"}, "bad gate");
  EXPECT_EQ(det->getReferenceCount(), 1);
  const dpsym::MotionResult r3 = det->apply(fs[3]);
  expectSameTracks(r3.tracks, byHand->update(measurementsOf(r3), 0.2), "after the refused setParams");
  // turning the tracker off: no tracks
  q.motion.tracker = false;
  det->setParams(q);
  det->apply(fs[0]);
  EXPECT_TRUE(det->apply(fs[1]).tracks.empty());
}

TEST(MotionTracker, FileStorageOfTheDetector) {
  cv::Ptr<MotionDetector> det = MotionDetector::create(nonDefaultParams());
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  det->write(out);
  const std::string yaml = out.releaseAndGetString();
  SCOPED_TRACE(yaml);
  cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  cv::Ptr<MotionDetector> det2 = MotionDetector::create();
  det2->read(in.root());
  expectSame(det2->getParams(), nonDefaultParams());
  // through a file: saveParams / loadParams of MotionDetectorParams
  for (const char* ext : {".yml", ".json", ".xml"}) {
    const std::string path = cv::tempfile(ext);
    dpsym::saveParams(path, nonDefaultParams());
    MotionDetectorParams back;
    dpsym::loadParams(path, back);
    expectSame(back, nonDefaultParams());
    // the same file serves TrackerParams (its "tracker" node)
    dpsym::TrackerParams tp;
    dpsym::loadParams(path, tp);
    EXPECT_EQ(tp.maxTracks, 7) << ext;
    std::remove(path.c_str());
  }
}

// ------------------------------------------------------------ soft signatures, noise threshold

// max(S - level, 0) summed per column in double (exact for these integer and
// half-integer terms, whatever the order).
Vec refSoft(const Grid& S, double level) {
  Vec s(S.empty() ? 0 : S[0].size(), 0.0);
  for (const auto& row : S)
    for (size_t x = 0; x < row.size(); ++x) s[x] += std::max(row[x] - level, 0.0);
  return s;
}

TEST(SoftSignature, SymmetryKindsAreColumnSumsOfS) {
  cv::RNG rng(51);
  int nonzero = 0;
  for (Border border : {Border::Clip, Border::Wrap})
    for (int i = 0; i < 4; ++i) {
      PipelineParams p = smallParams(border);
      const cv::Mat pano = randomPanorama(rng, rng.uniform(2, 7), rng.uniform(8, 36), CV_8UC1, 4);
      const RefChain ref = refPipeline(pano, p);
      for (auto [kind, level] : {std::pair{dpsym::SignatureKind::Symmetry, 0.0},
                                 std::pair{dpsym::SignatureKind::SymmetryAbove, 1.5},
                                 std::pair{dpsym::SignatureKind::SymmetryAbove, -2.0}}) {
        p.signature.kind = kind;
        p.signature.level = level;
        cv::Mat s, S, N, H;
        SignaturePipeline::create(p)->compute(pano, s, S, N, H);
        EXPECT_EQ(toVec(s), refSoft(ref.S, kind == dpsym::SignatureKind::Symmetry ? 0.0 : level));
        EXPECT_EQ(dpsym_test::compareGrid(H, CV_16UC1, ref.H, "H"), 0);  // the intermediates when asked for
        cv::Mat s1, s2;
        dpsym::panoramaSignature(pano, s1, p);
        dpsym::symmetrySignature(S, s2, kind == dpsym::SignatureKind::Symmetry ? 0.0 : level);
        EXPECT_EQ(toVec(s1), toVec(s));
        EXPECT_EQ(toVec(s2), toVec(s));
        nonzero += cv::countNonZero(s) > 0;
      }
    }
  EXPECT_GT(nonzero, 12);
  cv::Mat out;
  dpsym_test::expectCvError([&] { dpsym::symmetrySignature(cv::Mat(3, 3, CV_16UC1), out, NAN); },
                            dpsym_test::kValueErr, {"level"}, "NaN level");
  PipelineParams p;
  p.signature.level = INFINITY;
  dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {"level"}, "inf level");
}

TEST(SoftSignature, MotionDetectorComparesTheSoftSignatures) {
  cv::RNG rng(52);
  MotionDetectorParams p;
  p.pipeline = smallParams(Border::Wrap);
  p.pipeline.signature.kind = dpsym::SignatureKind::SymmetryAbove;
  p.pipeline.signature.level = 2;
  p.motion.roiWidth = 4;
  auto det = MotionDetector::create(p);
  const cv::Mat a = randomPanorama(rng, 5, 24, CV_8UC1, 4), b = randomPanorama(rng, 5, 24, CV_8UC1, 4);
  const Vec sa = refSoft(refPipeline(a, p.pipeline).S, 2), sb = refSoft(refPipeline(b, p.pipeline).S, 2);
  EXPECT_TRUE(det->apply(a).isReference);
  const dpsym::MotionResult r = det->apply(b);
  EXPECT_EQ(toVec(r.signature), sb);
  const Vec e = dpsym_test::refError(sa, sb);
  EXPECT_EQ(toVec(r.error), e);
  EXPECT_EQ(r.roi.center, dpsym_test::refArgmax(e));
  EXPECT_TRUE(std::isnan(r.noise));
  EXPECT_EQ(r.threshold, p.pipeline.symmetry.threshold);
}

// The noise estimate written out: sorted |I(y,x+1) - I(y,x)|, element (n-1)/2.
double refNoise(const cv::Mat& img) {
  std::vector<double> d;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x + 1 < img.cols; ++x) d.push_back(std::abs(img.at<uchar>(y, x + 1) - img.at<uchar>(y, x)));
  std::sort(d.begin(), d.end());
  return d[(d.size() - 1) / 2] / (0.6745 * std::sqrt(2.0));
}

TEST(NoiseThreshold, ThresholdIsFactorTimesTheEstimate) {
  cv::RNG rng(53);
  for (int i = 0; i < 6; ++i) {
    PipelineParams p = smallParams(Border::Wrap);
    const cv::Mat pano = randomPanorama(rng, 4, 30, CV_8UC1, i < 2 ? 2 : 12);
    const double sigma = refNoise(pano);
    p.noiseThreshold.factor = 1.5;
    p.noiseThreshold.minimum = i == 0 ? 0.25 : 2.0;
    const double T = std::max(1.5 * sigma, p.noiseThreshold.minimum);
    PipelineParams fixed = p;
    fixed.noiseThreshold.factor = 0;
    fixed.symmetry.threshold = T;
    auto pipe = SignaturePipeline::create(p);
    cv::Mat s;
    pipe->compute(pano, s);
    EXPECT_EQ(toVec(s), refPipeline(pano, fixed).signature) << i;
    EXPECT_EQ(pipe->getLastStats().noise, sigma);
    EXPECT_EQ(pipe->getLastStats().threshold, T);
    EXPECT_EQ(dpsym::pipelineThreshold(pano, p), T);
    MotionDetectorParams mp;
    mp.pipeline = p;
    const dpsym::MotionResult r = MotionDetector::create(mp)->apply(pano);
    EXPECT_EQ(r.noise, sigma);
    EXPECT_EQ(r.threshold, T);
  }
  PipelineParams p;
  p.noiseThreshold.factor = -1;
  dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {"factor"}, "factor < 0");
  p.noiseThreshold.factor = 1;
  p.noiseThreshold.minimum = 0;
  dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {"minimum"}, "minimum 0");
}

TEST(SoftSignature, FileNodesRoundTripAndDefaultToThePaper) {
  PipelineParams p;
  p.signature.kind = dpsym::SignatureKind::SymmetryAbove;
  p.signature.level = 7.5;
  p.noiseThreshold.factor = 3;
  p.noiseThreshold.minimum = 4;
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  p.write(out);
  const std::string yaml = out.releaseAndGetString();
  EXPECT_NE(yaml.find("kind: symmetry_above"), std::string::npos) << yaml;
  cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  PipelineParams q;
  q.read(in.root());
  EXPECT_EQ(q.signature.kind, dpsym::SignatureKind::SymmetryAbove);
  EXPECT_EQ(q.signature.level, 7.5);
  EXPECT_EQ(q.noiseThreshold.factor, 3);
  EXPECT_EQ(q.noiseThreshold.minimum, 4);
  cv::FileStorage old("%YAML:1.0\n---\nsymmetry: { threshold: 50 }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
  PipelineParams r;
  r.read(old.root());
  EXPECT_EQ(r.signature.kind, dpsym::SignatureKind::Axes);
  EXPECT_EQ(r.noiseThreshold.factor, 0);
}

}  // namespace
