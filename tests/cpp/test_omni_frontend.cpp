// Unit tests of dpsym::OmniFrontEnd: pre-processing then panorama remap
// behind the dpsym::FrontEnd interface the signature pipeline takes, the
// derived mirror region, the "frontend" parameter node, concurrent use and
// bad input.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <dpsym/omni_frontend.hpp>

#include <string>
#include <thread>
#include <vector>

#include "omni_test_util.hpp"

namespace {

using dpsym_test::expectCvError;
using dpsym_test::makeParams;
using dpsym_test::makeRegion;

using dpsym::MirrorRegion;
using dpsym::PreprocessParams;

// The test's mirror, its image centre at `centre`.
dpsym::HyperbolicMirror mirrorAt(cv::Point2d centre) {
  dpsym::HyperbolicMirror h;
  h.a = 30;
  h.b = 40;
  h.f = 320;
  h.centre = centre;
  return h;
}

dpsym::OmniFrontEndParams frontEndParams() {
  dpsym::OmniFrontEndParams p;
  p.imageSize = cv::Size(320, 240);
  p.model = mirrorAt(cv::Point2d(161, 118));
  p.region = makeRegion(161, 118, 20, 105);
  p.preprocess = makeParams(true, true, true, 3, true);
  p.panorama.width = 360;
  p.panorama.height = 60;
  p.panorama.minElevation = -45;
  p.panorama.maxElevation = 15;
  return p;
}

TEST(OmniFrontEnd, IsPreprocessingThenRemap) {
  cv::RNG rng(67);
  cv::Mat frame(240, 320, CV_8UC3);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(frame, frame, cv::Size(7, 7), 2);
  const dpsym::OmniFrontEndParams p = frontEndParams();
  cv::Ptr<dpsym::FrontEnd> fe = dpsym::OmniFrontEnd::create(p);  // used through the pipeline's interface
  cv::Mat pano;
  fe->apply(frame, pano);
  ASSERT_EQ(pano.type(), CV_8UC1);
  ASSERT_EQ(pano.size(), cv::Size(360, 60));
  cv::Mat pre, want;
  dpsym::preprocessFrame(frame, pre, p.preprocess, *p.region);
  dpsym::PanoramaRemapper::create(p.model, p.imageSize, p.panorama, p.region)->remap(pre, want);
  EXPECT_EQ(cv::norm(pano, want, cv::NORM_INF), 0.0);
  // colour stays colour without grayscale
  dpsym::OmniFrontEndParams c = p;
  c.preprocess.grayscale = false;
  dpsym::OmniFrontEnd::create(c)->apply(frame, pano);
  EXPECT_EQ(pano.type(), CV_8UC3);
}

TEST(OmniFrontEnd, DerivedRegion) {
  dpsym::OmniFrontEndParams p = frontEndParams();
  p.region.reset();
  auto fe = dpsym::OmniFrontEnd::create(p);
  const MirrorRegion fp = fe->getRemapper()->footprint();
  EXPECT_EQ(fe->getRegion().outerRadius, fp.outerRadius);
  EXPECT_EQ(fe->getRegion().innerRadius, fp.innerRadius);
  EXPECT_FALSE(fe->getRemapper()->getRegion().has_value());
  dpsym::PolarUnwrap pu;
  pu.centre = cv::Point2d(150, 120);
  pu.innerRadius = 25;
  pu.outerRadius = 100;
  p.model = pu;
  fe = dpsym::OmniFrontEnd::create(p);
  EXPECT_EQ(fe->getRegion().centre, cv::Point2d(150, 120));
  EXPECT_EQ(fe->getRegion().innerRadius, 25);
  EXPECT_EQ(fe->getRegion().outerRadius, 100);
}

TEST(OmniFrontEnd, ParameterFileRoundTrip) {
  const dpsym::OmniFrontEndParams p = frontEndParams();
  auto fe = dpsym::OmniFrontEnd::create(p);
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "frontend" << "{";
  fe->write(fs);
  fs << "}";
  const std::string text = fs.releaseAndGetString();
  cv::FileStorage in(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  dpsym::OmniFrontEndParams q;  // defaults differ: every field comes from the file
  q.read(in["frontend"]);
  EXPECT_EQ(q.imageSize, cv::Size(320, 240));
  EXPECT_EQ(q.model.type, dpsym::MirrorModelType::Hyperbolic);
  EXPECT_EQ(q.model.hyperbolic.f, 320);
  ASSERT_TRUE(q.region.has_value());
  EXPECT_EQ(q.region->innerRadius, 20);
  EXPECT_EQ(q.panorama.width, 360);
  EXPECT_EQ(q.panorama.minElevation, -45);
  EXPECT_EQ(q.preprocess.medianKsize, 3);
  // and through cv::Algorithm::read
  auto other = dpsym::OmniFrontEnd::create(dpsym::PolarUnwrap(), cv::Size(640, 480));
  other->read(in["frontend"]);
  cv::Mat frame(240, 320, CV_8UC1), a, b;
  cv::randu(frame, 0, 256);
  fe->apply(frame, a);
  other->apply(frame, b);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST(OmniFrontEnd, ConcurrentApplyEqualsSerial) {
  auto fe = dpsym::OmniFrontEnd::create(frontEndParams());
  std::vector<cv::Mat> frames(4), serial(4), parallel(4);
  cv::RNG rng(68);
  for (auto& f : frames) {
    f.create(240, 320, CV_8UC3);
    rng.fill(f, cv::RNG::UNIFORM, 0, 256);
  }
  for (int i = 0; i < 4; ++i) fe->apply(frames[i], serial[i]);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) threads.emplace_back([&, i] { fe->apply(frames[i], parallel[i]); });
  for (auto& t : threads) t.join();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(cv::norm(serial[i], parallel[i], cv::NORM_INF), 0.0);
}

TEST(OmniFrontEnd, ApplyWithPlainGivesThePanoramaAndTheUnequalisedOneOfTheSamePreprocessing) {
  cv::RNG rng(69);
  cv::Mat frame(240, 320, CV_8UC3);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(frame, frame, cv::Size(5, 5), 1.5);
  for (int variant = 0; variant < 5; ++variant) {
    SCOPED_TRACE(variant);
    dpsym::OmniFrontEndParams p = frontEndParams();
    if (variant == 1) p.preprocess.equalization = dpsym::Equalization::Clahe;
    if (variant == 2) p.preprocess.grayscale = false;  // colour panoramas, equalised through the luma
    if (variant == 3) p.preprocess.equalize = false;   // both are the plain panorama
    if (variant == 4) {                                // no median, derived region
      p.preprocess.median = false;
      p.region.reset();
    }
    auto fe = dpsym::OmniFrontEnd::create(p);
    cv::Mat pano, plain;
    fe->applyWithPlain(frame, pano, plain);
    // the references: each panorama by preprocessFrame and the remap on its own
    const MirrorRegion region = fe->getRegion();
    dpsym::PreprocessParams q = p.preprocess;
    q.equalize = false;
    cv::Mat pre, prePlain, want, wantPlain;
    dpsym::preprocessFrame(frame, pre, p.preprocess, region);
    dpsym::preprocessFrame(frame, prePlain, q, region);
    auto remapper = dpsym::PanoramaRemapper::create(p.model, p.imageSize, p.panorama, p.region);
    remapper->remap(pre, want);
    remapper->remap(prePlain, wantPlain);
    ASSERT_EQ(pano.type(), want.type());
    ASSERT_EQ(plain.type(), wantPlain.type());
    ASSERT_EQ(pano.size(), want.size());
    ASSERT_EQ(plain.size(), wantPlain.size());
    EXPECT_EQ(cv::norm(pano, want, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(plain, wantPlain, cv::NORM_INF), 0.0);
    if (variant != 3) {
      EXPECT_GT(cv::norm(pano, plain, cv::NORM_INF), 0.0);  // equalisation did something
    }
  }
  // a frame of another size is the same error as apply's
  auto fe = dpsym::OmniFrontEnd::create(frontEndParams());
  cv::Mat small(100, 100, CV_8UC1, cv::Scalar(7)), pano, plain;
  expectCvError([&] { fe->applyWithPlain(small, pano, plain); }, cv::Error::StsUnmatchedSizes,
                "frame is 100x100 but the front end was built for 320x240");
}

// The front end keeps its pre-processing images between calls (detail::
// PreprocessWork): a stream of calls, apply and applyWithPlain mixed, grey
// and colour frames, and a new region by setParams (the inverse mask is
// made again) give what a fresh front end gives for each call.
TEST(OmniFrontEnd, KeptImagesGiveWhatAFreshFrontEndGives) {
  cv::RNG rng(70);
  dpsym::OmniFrontEndParams p = frontEndParams();
  auto kept = dpsym::OmniFrontEnd::create(p);
  for (int i = 0; i < 12; ++i) {
    SCOPED_TRACE(i);
    if (i == 6) {  // another mirror, region and median: the kept images (the inverse mask) are the old one's
      p.model = mirrorAt(cv::Point2d(140, 125));
      p.region = makeRegion(140, 125, 20, 105);
      p.preprocess.medianKsize = 5;
      kept->setParams(p);
    }
    if (i == 9) {  // every step off: the remap reads the frame itself
      p.preprocess = makeParams(false, false, false, 3, false);
      kept->setParams(p);
    }
    cv::Mat frame(240, 320, i % 3 == 2 ? CV_8UC1 : CV_8UC3);
    rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(frame, frame, cv::Size(5, 5), 1.5);
    auto fresh = dpsym::OmniFrontEnd::create(p);
    cv::Mat a, b, aPlain, bPlain;
    if (i % 2) {
      kept->applyWithPlain(frame, a, aPlain);
      fresh->applyWithPlain(frame, b, bPlain);
      ASSERT_EQ(aPlain.size(), bPlain.size());
      EXPECT_EQ(cv::norm(aPlain, bPlain, cv::NORM_INF), 0.0);
    } else {
      kept->apply(frame, a);
      fresh->apply(frame, b);
    }
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.type(), b.type());
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
    // and the one-shot reference of the steps
    cv::Mat pre, want;
    dpsym::preprocessFrame(frame, pre, p.preprocess, fresh->getRegion());
    dpsym::PanoramaRemapper::create(p.model, p.imageSize, p.panorama, p.region)->remap(pre, want);
    EXPECT_EQ(cv::norm(a, want, cv::NORM_INF), 0.0);
  }
}

TEST(OmniFrontEnd, BadInputIsAClearError) {
  auto fe = dpsym::OmniFrontEnd::create(frontEndParams());
  cv::Mat pano;
  expectCvError([&] { fe->apply(cv::Mat(240, 321, CV_8UC3, cv::Scalar(0)), pano); }, cv::Error::StsUnmatchedSizes,
                "frame is 321x240 but the front end was built for 320x240");
  expectCvError([&] { fe->apply(cv::Mat(240, 320, CV_32FC1, cv::Scalar(0)), pano); },
                cv::Error::StsUnsupportedFormat, "frame has type");
  dpsym::OmniFrontEndParams p = frontEndParams();
  p.region = makeRegion(400, 100, 0, 50);
  expectCvError([&] { dpsym::OmniFrontEnd::create(p); }, cv::Error::StsOutOfRange, "region centre");
  p = frontEndParams();
  p.panorama.minElevation = 80;
  p.panorama.maxElevation = 85;
  expectCvError([&] { dpsym::OmniFrontEnd::create(p); }, cv::Error::StsOutOfRange, "no elevation of");
}

}  // namespace
