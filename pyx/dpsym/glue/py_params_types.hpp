// The parameter structs Python can make by name: one line per struct type
// (a new field needs nothing here).
#ifndef DPSYM_PY_PARAMS_TYPES_HPP
#define DPSYM_PY_PARAMS_TYPES_HPP

#include <memory>
#include <string>

#include <dpsym/decision.hpp>
#include <dpsym/intensity.hpp>
#include <dpsym/localisation.hpp>
#include <dpsym/mirror.hpp>
#include <dpsym/panorama.hpp>
#include <dpsym/pipeline.hpp>
#include <dpsym/preprocess.hpp>
#include <dpsym/sequence.hpp>
#include <dpsym/symmetry.hpp>
#include <dpsym/tracking.hpp>

#include "py_params.hpp"

namespace dpsym_py {

template <class... P>
struct ParamsTypes {
    static std::shared_ptr<AnyParams> make(const std::string& type) {
        std::shared_ptr<AnyParams> out;
        ((type == P::kTypeName ? (void)(out = holdParams(std::make_shared<P>())) : (void)0), ...);
        if (!out) DPSYM_FAIL(cv::Error::StsBadArg, "no dpsym parameter type '%s'", type.c_str());
        return out;
    }
};

using KnownParams =
    ParamsTypes<dpsym::SymmetryParams, dpsym::AxesParams, dpsym::HysteresisParams, dpsym::MotionParams,
                dpsym::SignatureParams, dpsym::NoiseThresholdParams, dpsym::PipelineParams, dpsym::MirrorRegion,
                dpsym::HyperbolicMirror, dpsym::UnifiedModel, dpsym::PolarUnwrap, dpsym::PanoramaParams,
                dpsym::PreprocessParams, dpsym::TrackerParams, dpsym::LocalisationParams, dpsym::MapFrontEndParams,
                dpsym::MapSettings, dpsym::SequenceParams,
                dpsym::FusedMotionParams, dpsym::IntensityMotionParams>;

// A new struct of the type named `type`, holding its defaults.
inline std::shared_ptr<AnyParams> makeParams(const std::string& type) { return KnownParams::make(type); }

}  // namespace dpsym_py

#endif
