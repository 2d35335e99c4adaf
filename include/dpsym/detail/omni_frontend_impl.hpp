// Implementation of omni_frontend.hpp: pre-processing with the region's mask
// computed once, then the panorama remap.
// Included at the end of omni_frontend.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_OMNI_FRONTEND_IMPL_HPP
#define DPSYM_DETAIL_OMNI_FRONTEND_IMPL_HPP

#include <mutex>
#include <optional>

#include <opencv2/core.hpp>

#include "../omni_frontend.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

class OmniFrontEndImpl final : public OmniFrontEnd {
public:
    explicit OmniFrontEndImpl(const OmniFrontEndParams& p) { setParams(p); }

    void apply(cv::InputArray frame, cv::OutputArray panorama) override {
        const cv::Mat f = frame.getMat();
        checkFrame(f);
        Work w(*this);
        remapper_->remap(preprocessSteps(f, params_.preprocess, mask_, w.work), panorama);
    }
    void applyWithPlain(cv::InputArray frame, cv::OutputArray panorama, cv::OutputArray plain) override {
        const cv::Mat f = frame.getMat();
        checkFrame(f);
        PreprocessParams unequalised = params_.preprocess;
        unequalised.equalize = false;
        Work w(*this);
        const cv::Mat pre = preprocessSteps(f, unequalised, mask_, w.work);  // the steps before equalisation, once
        if (params_.preprocess.equalize) {
            equalizeStep(pre, w.work.equalised, params_.preprocess, mask_, &w.work);
            remapper_->remap(w.work.equalised, panorama);
        } else {
            remapper_->remap(pre, panorama);
        }
        remapper_->remap(pre, plain);
    }
    void preprocess(cv::InputArray frame, cv::OutputArray out) const override {
        const cv::Mat f = frame.getMat();
        checkFrame(f);
        preprocessMasked(f, out, params_.preprocess, mask_);
    }

    cv::Ptr<PanoramaRemapper> getRemapper() const override { return remapper_; }
    MirrorRegion getRegion() const override { return region_; }
    OmniFrontEndParams getParams() const override { return params_; }

    void setParams(const OmniFrontEndParams& p) override {
        p.validate();
        // The remap sees the mirror region only when one is given (or the
        // polar annulus): a derived footprint holds every valid pixel anyway.
        std::optional<MirrorRegion> remapRegion = p.region;
        if (!remapRegion && p.model.type == MirrorModelType::Polar) remapRegion = p.model.polar.region();
        cv::Ptr<PanoramaRemapper> r = PanoramaRemapper::create(p.model, p.imageSize, p.panorama, remapRegion);
        MirrorRegion region = remapRegion ? *remapRegion : r->footprint();
        region.validate(p.imageSize);
        mask_ = p.preprocess.needsRegion() ? region.mask(p.imageSize) : cv::Mat();
        {
            std::lock_guard<std::mutex> lock(workMutex_);
            work_ = PreprocessWork();  // its notMask is the old mask's
        }
        region_ = region;
        remapper_ = r;
        params_ = p;
    }

    void read(const cv::FileNode& fn) override {
        OmniFrontEndParams p = params_;
        p.read(fn);
        setParams(p);
    }
    void write(cv::FileStorage& fs) const override {
        writeFormat(fs);
        params_.write(fs);
    }
    cv::String getDefaultName() const override { return "dpsym.OmniFrontEnd"; }

private:
    void checkFrame(const cv::Mat& f) const {
        check8UImage(f, "frame");
        checkFrameSize(f, params_.imageSize, "the front end");
    }

    // The pre-processing images of a call: the front end's own (kept between
    // frames) when no other thread's call holds them, else new ones (calls
    // from several threads at once stay safe).
    struct Work {
        explicit Work(OmniFrontEndImpl& fe) : owner(fe), lock(fe.workMutex_, std::try_to_lock) {
            if (lock.owns_lock()) work = std::move(fe.work_);
        }
        ~Work() {
            if (lock.owns_lock()) owner.work_ = std::move(work);
        }
        OmniFrontEndImpl& owner;
        std::unique_lock<std::mutex> lock;
        PreprocessWork work;
    };

    OmniFrontEndParams params_;
    MirrorRegion region_;
    cv::Mat mask_;  // region_.mask(), computed once
    cv::Ptr<PanoramaRemapper> remapper_;
    std::mutex workMutex_;
    PreprocessWork work_;  // the last call's images (Work)
};

}  // namespace detail

inline cv::Ptr<OmniFrontEnd> OmniFrontEnd::create(const OmniFrontEndParams& params) {
    return cv::makePtr<detail::OmniFrontEndImpl>(params);
}

}  // namespace dpsym

#endif
