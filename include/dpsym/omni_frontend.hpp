// The catadioptric front end: a raw camera frame -> pre-processing (mirror
// region, median, masked equalisation) -> panorama remap. A dpsym::FrontEnd,
// so the signature pipeline can start from raw camera frames.
//
//   dpsym::OmniFrontEndParams p;
//   p.imageSize = {640, 480};
//   p.model = dpsym::PolarUnwrap{{320, 240}, 50, 230};
//   auto fe = dpsym::OmniFrontEnd::create(p);
//   fe->apply(frame, panorama);
//
// In a parameter file the node "frontend" holds image_width, image_height and
// the sub-nodes model, region (optional), preprocess and panorama.
#ifndef DPSYM_OMNI_FRONTEND_HPP
#define DPSYM_OMNI_FRONTEND_HPP

#include <optional>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "frontend.hpp"
#include "mirror.hpp"
#include "panorama.hpp"
#include "preprocess.hpp"

namespace dpsym {

struct OmniFrontEndParams {
    cv::Size imageSize{640, 480};
    MirrorModel model;
    std::optional<MirrorRegion> region;
    PreprocessParams preprocess;
    PanoramaParams panorama;

    static constexpr const char* kTypeName = "OmniFrontEndParams";
    static constexpr const char* kNodeName = "frontend";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.imageSize, fieldName("image_size", "image_width", "image_height"), accept::anything(),
          "size of the raw frames");
        v(s.model, "model", "the mirror model: a node with `type` (hyperbolic, unified, polar) and its fields");
        v(s.region, "region",
          "the mirror region of pre-processing and the remap; absent: a polar unwrap's own annulus, "
          "else the footprint of the panorama on the image");
        v(s.preprocess, "preprocess", "pre-processing of the raw frames");
        v(s.panorama, "panorama", "the panorama's geometry");
    }

    void validate() const {
        detail::checkImageSize(imageSize, "image size");
        model.validate();
        if (region) region->validate(imageSize);
        preprocess.validate();
        panorama.validate(model.hasElevation());
    }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

class OmniFrontEnd : public FrontEnd {
public:
    static cv::Ptr<OmniFrontEnd> create(const OmniFrontEndParams& params);
    static cv::Ptr<OmniFrontEnd> create(const MirrorModel& model, cv::Size imageSize,
                                        const PanoramaParams& panorama = PanoramaParams(),
                                        const PreprocessParams& preprocess = PreprocessParams(),
                                        const std::optional<MirrorRegion>& region = std::nullopt) {
        OmniFrontEndParams p;
        p.imageSize = imageSize;
        p.model = model;
        p.region = region;
        p.preprocess = preprocess;
        p.panorama = panorama;
        return create(p);
    }

    // frame: imageSize, CV_8UC1 or CV_8UC3 (BGR); panorama: CV_8UC1 (grayscale
    // on) or the frame's channel count, panorama.width x panorama.height.
    // Safe to call from several threads at once (the front end keeps its
    // pre-processing images between frames for one call at a time; a call
    // beside it makes its own).
    using FrontEnd::apply;
    // apply(frame, panorama) and, from the same pre-processing, `plain`: the
    // panorama of this front end with preprocess.equalize off (what a front
    // end of those parameters gives, bit for bit), for the
    // illumination-normalised detectors. Saves the twin front end's grey
    // conversion, region extraction and median.
    virtual void applyWithPlain(cv::InputArray frame, cv::OutputArray panorama, cv::OutputArray plain) = 0;
    // The pre-processed raw frame (before the remap).
    virtual void preprocess(cv::InputArray frame, cv::OutputArray out) const = 0;

    virtual cv::Ptr<PanoramaRemapper> getRemapper() const = 0;
    // The region in use (given, or derived as described in OmniFrontEndParams).
    virtual MirrorRegion getRegion() const = 0;
    virtual OmniFrontEndParams getParams() const = 0;
    virtual void setParams(const OmniFrontEndParams& params) = 0;
};

}  // namespace dpsym

#include "detail/omni_frontend_impl.hpp"

#endif
