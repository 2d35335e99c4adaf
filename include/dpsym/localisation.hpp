// Localisation by place descriptors of 360-degree panoramas: a place map with
// the heading from the circular shift (docs/localisation.md).
//
//   dpsym::LocalisationParams p;                    // descriptor "axes", 1 band
//   auto map = dpsym::PlaceMap::create(p);
//   cv::Mat d;
//   dpsym::placeDescriptor(H, d, p);                // B x W CV_64F (H: the hysteresis image)
//   map->add(d, "kitchen", dpsym::PlacePose{1.0, 2.0, 90.0});
//   for (const dpsym::PlaceMatch& m : map->locate(query, 5))
//       std::cout << m.label << " " << m.score << " " << m.heading << "\n";
//   map->setSettings(dpsym::MapSettings{});         // the front end and pipeline of the descriptors
//   map->save("map.yml");                           // PlaceMap::load("map.yml")
//
// A descriptor is a B x W CV_64F matrix, one row per horizontal band of the
// panorama, one column per panorama column (placeDescriptor builds it from H,
// S or the grey panorama). A turn of the robot is a circular shift of its
// columns. The correlation descriptors (axes, symmetry, column_means) are
// compared by normalised circular cross-correlation computed with cv::dft;
// the Fourier signature (fourier) by the L1 distance of the magnitudes of
// its first DFT coefficients, with the heading from the phase of the first.
//
// Map file: a FileStorage file with dpsym_format 1, dpsym_params "PlaceMap",
// dpsym_map_format (the map layout version, 2), the node "localisation" (the
// parameters), the node "settings" when the map has them (MapSettings: the
// front end and the signature pipeline its descriptors were made with) and
// the node "places". A file of map format 1 (no "settings") loads with none.
#ifndef DPSYM_LOCALISATION_HPP
#define DPSYM_LOCALISATION_HPP

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "mirror.hpp"
#include "panorama.hpp"
#include "params.hpp"
#include "pipeline.hpp"

namespace dpsym {

// What a descriptor's rows are (each row one band of the panorama's rows).
enum class PlaceDescriptor {
    Axes,         // column sums of H (the paper's axes signature), per band
    Symmetry,     // column sums of S (no non-maximum suppression), per band
    ColumnMeans,  // grey-level column means of the panorama, per band (baseline)
    Fourier,      // grey-level column means, compared by DFT magnitudes (baseline, Menegatti et al.)
    Multi,        // two cues: the bands of S and the grey-level bands, each band weighted to a set energy
};

namespace detail {
inline constexpr std::pair<PlaceDescriptor, const char*> kPlaceDescriptorNames[] = {
    {PlaceDescriptor::Axes, "axes"},
    {PlaceDescriptor::Symmetry, "symmetry"},
    {PlaceDescriptor::ColumnMeans, "column_means"},
    {PlaceDescriptor::Fourier, "fourier"},
    {PlaceDescriptor::Multi, "multi"}};
}  // namespace detail

// The symmetry cue of the multi descriptor.
enum class MultiCue {
    Symmetry,  // column sums of S per band
    Axes,      // column sums of H per band (the paper's axes signature)
    Both,      // both: the bands of H and of S, axes_share of the symmetry weight to H, the rest to S
};

namespace detail {
inline constexpr std::pair<MultiCue, const char*> kMultiCueNames[] = {{MultiCue::Symmetry, "symmetry"},
                                                                      {MultiCue::Axes, "axes"},
                                                                      {MultiCue::Both, "both"}};
}  // namespace detail

struct LocalisationParams {
    PlaceDescriptor descriptor = PlaceDescriptor::Axes;
    int bands = 1;                 // horizontal bands of the panorama, one descriptor row each
    int fourierCoefficients = 16;  // K: DFT coefficients 0..K-1 per band (fourier)
    int candidates = 64;           // places verified by the full correlation; 0: every place
    double symmetryWeight = 0.5;   // multi: the symmetry cue's share w of the score (the grey cue's 1 - w)
    MultiCue symmetryCue = MultiCue::Symmetry;  // multi: S, H or both beside the grey levels
    double axesShare = 0.5;        // multi, cue both: H's share a of the symmetry weight (S's 1 - a)

    static constexpr const char* kTypeName = "LocalisationParams";
    static constexpr const char* kNodeName = "localisation";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.descriptor, "descriptor", detail::kPlaceDescriptorNames,
          "axes: column sums of H; symmetry: column sums of S; column_means: grey-level column means; "
          "fourier: DFT magnitudes of the grey-level column means; multi: the bands of S and the grey-level "
          "bands together (2 x bands rows), weighted by symmetry_weight");
        v(s.bands, "bands", accept::between(1, 4096),
          "the panorama's rows split into this many horizontal bands (band b: rows floor(b*R/B) to "
          "floor((b+1)*R/B)-1), one descriptor row each");
        v(s.fourierCoefficients, "fourier_coefficients", accept::atLeast(1),
          "fourier: the DFT coefficients 0..K-1 of each band compared (at most W/2+1)");
        v(s.candidates, "candidates", accept::atLeast(0),
          "correlation descriptors: the places of largest spectral bound verified by the full circular "
          "correlation; 0: every place");
        v(s.symmetryWeight, "symmetry_weight", accept::between(0, 1),
          "multi: the score is w times the mean band correlation of S plus 1 - w times that of the grey "
          "levels (each band of each cue normalised to energy w / bands, (1 - w) / bands)");
        v(s.symmetryCue, "symmetry_cue", detail::kMultiCueNames,
          "multi: the symmetry cue, the band sums of S (symmetry), of H (axes) or of both (both: 3 x bands rows)");
        v(s.axesShare, "axes_share", accept::between(0, 1),
          "multi with symmetry_cue both: the bands of H weigh a times the symmetry weight w, those of S (1 - a) "
          "times it (each band of H normalised to energy w a / bands, of S w (1 - a) / bands)");
    }
    void validate() const { validateFields(*this); }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// How a map's recordings became panoramas: the front-end choice of the
// command line (dpsym.frontend.FrontEndSpec), stored with the map so that its
// queries are made the same way. Every field is written whatever the kind;
// the fields of other kinds keep their defaults and are not used.
enum class MapFrontEndKind {
    Panorama,    // the frames are panoramas already (no front end)
    Polar,       // no calibration: the rim found on the first frame, unwrapped linearly in radius
    Annulus,     // no calibration: a known ring (annulus) unwrapped linearly in radius
    Hyperbolic,  // a hyperboloidal mirror (hyperbolic)
    Omnidir,     // a cv::omnidir calibration (omnidir)
    File,        // a front-end file (OmniFrontEnd::save): not stored, the file is given again to locate
};

namespace detail {
inline constexpr std::pair<MapFrontEndKind, const char*> kMapFrontEndKindNames[] = {
    {MapFrontEndKind::Panorama, "panorama"}, {MapFrontEndKind::Polar, "polar"},
    {MapFrontEndKind::Annulus, "annulus"},   {MapFrontEndKind::Hyperbolic, "hyperbolic"},
    {MapFrontEndKind::Omnidir, "omnidir"},   {MapFrontEndKind::File, "file"}};
}  // namespace detail

struct MapFrontEndParams {
    MapFrontEndKind kind = MapFrontEndKind::Polar;
    int width = 720;              // panorama columns (polar, annulus, hyperbolic, omnidir)
    int height = 0;               // panorama rows; 0 (polar, annulus only): one row per pixel of radius
    double minElevation = -40.0;  // degrees (hyperbolic, omnidir)
    double maxElevation = 20.0;
    double inner = 0.2;           // polar: the inner radius as a fraction of the rim radius
    PolarUnwrap annulus;          // annulus: its centre and radii
    HyperbolicMirror hyperbolic;  // hyperbolic: the mirror
    UnifiedModel omnidir;         // omnidir: the calibration

    static constexpr const char* kTypeName = "MapFrontEndParams";
    static constexpr const char* kNodeName = "front_end";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.kind, "kind", detail::kMapFrontEndKindNames,
          "panorama: the frames are panoramas; polar: the rim found on the first frame; annulus, hyperbolic, "
          "omnidir: that node; file: a front-end file, given again to locate");
        v(s.width, "width", accept::between(1, detail::kMaxRemapSide), "panorama columns");
        v(s.height, "height", accept::between(0, detail::kMaxRemapSide),
          "panorama rows; 0 (polar, annulus): one row per pixel of radius");
        v(s.minElevation, "min_elevation", accept::anything(), "degrees, hyperbolic and omnidir: the bottom edge");
        v(s.maxElevation, "max_elevation", accept::anything(), "degrees, hyperbolic and omnidir: the top edge");
        v(s.inner, "inner", Accepts(0, 1, false, true), "polar: the inner radius as a fraction of the rim radius");
        v(s.annulus, "annulus", "annulus: the ring unwrapped");
        v(s.hyperbolic, "hyperbolic", "hyperbolic: the mirror (centre: the image centre of its axis)");
        v(s.omnidir, "omnidir", "omnidir: the cv::omnidir calibration");
    }

    bool hasElevation() const { return kind == MapFrontEndKind::Hyperbolic || kind == MapFrontEndKind::Omnidir; }

    // The panorama geometry of the kind, as its front end is built with
    // (height 0: one row per pixel of radius, replaced by 1 for the check).
    PanoramaParams panorama() const {
        PanoramaParams g;
        g.width = width;
        g.height = height > 0 ? height : 1;
        g.minElevation = minElevation;
        g.maxElevation = maxElevation;
        return g;
    }

    void validate() const {
        validateFields(*this);
        if (hasElevation() && height == 0)
            DPSYM_FAIL(cv::Error::StsOutOfRange, "height must be >= 1 for the front end '%s', got 0",
                       detail::enumName(detail::kMapFrontEndKindNames, kind));
        panorama().validate(hasElevation());
    }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// What a map's descriptors were made with, besides its LocalisationParams:
// the front end and the signature pipeline (node "settings" of a map file).
struct MapSettings {
    MapFrontEndParams frontEnd;
    PipelineParams pipeline;

    static constexpr const char* kTypeName = "MapSettings";
    static constexpr const char* kNodeName = "settings";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.frontEnd, "front_end", "how the frames became panoramas");
        v(s.pipeline, "pipeline", "the signature pipeline (DPS, axes, hysteresis, ...) of the descriptors");
    }
    void validate() const { validateFields(*this); }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// Where a place was recorded: position (any unit) and heading in degrees.
struct PlacePose {
    double x = 0.0;
    double y = 0.0;
    double heading = 0.0;
};

// One ranked place.
struct PlaceMatch {
    int index = -1;      // the place's index (order of add)
    std::string label;   // its label
    double score = 0.0;  // larger is better: correlation in [-1, 1]; fourier: minus the L1 distance / W
    // The query's descriptor is the place's rolled by `shift` columns,
    // query(x) ~ place((x - shift) mod W), shift in [-W/2, W/2),
    // to a fraction of a column (parabolic peak interpolation).
    double shift = 0.0;
    // The query's heading minus the place's, degrees in [-180, 180): -shift * 360 / W
    // (a landmark at bearing b in the place is at b - heading in the query).
    double heading = 0.0;
    std::optional<PlacePose> pose;  // the place's pose, when it was given
};

// The heading in degrees of a query relative to a place it matches at the
// circular shift `shift` (query(x) ~ place((x - shift) mod W), as
// PlaceMatch::shift): -shift * 360 / width wrapped to [-180, 180). The one
// definition PlaceMap::locate and the Python sequence matcher use. Errors:
// width < 1, shift not finite.
inline double shiftHeading(double shift, int width);

// The descriptor of a panorama (B x W CV_64F, B = params.bands, W its width):
// axes: `image` is H; symmetry: S; column_means and fourier: the grey
// panorama (multi: the overload below, of S and the grey panorama). Row b holds the column sums (axes, symmetry) or column means
// (column_means, fourier) of the image's rows floor(b*R/B) .. floor((b+1)*R/B)-1.
// `image`: single channel CV_8U, CV_16U or CV_32F with at least B rows.
inline void placeDescriptor(cv::InputArray image, cv::OutputArray descriptor, const LocalisationParams& params);

// The multi-cue descriptor (params.descriptor multi; docs/localisation.md,
// "The multi-cue descriptor"): 2B x W CV_64F, rows 0 .. B-1 the column sums
// of the bands of `symmetry` (S, or H when params.symmetry_cue is axes), rows
// B .. 2B-1 the column means of the bands of `grey` (the grey panorama, the
// same size), each row less its mean
// and scaled to the norm sqrt(w / B) (S) or sqrt((1 - w) / B) (grey), w =
// symmetry_weight (a flat row stays zeros). The map's correlation of two such
// descriptors is then w times the mean band correlation of S plus (1 - w)
// times that of the grey levels: no cue drowns the other whatever its scale.
inline void placeDescriptor(cv::InputArray symmetry, cv::InputArray grey, cv::OutputArray descriptor,
                            const LocalisationParams& params);

// The multi-cue descriptor of every symmetry cue (params.descriptor multi):
// rows 0 .. B-1 the bands of H (symmetry_cue axes), of S (symmetry), or of
// H then rows B .. 2B-1 those of S (both: H's rows at the norm sqrt(w a /
// B), S's at sqrt(w (1 - a) / B), a = axes_share), then the B grey bands
// at sqrt((1 - w) / B); each row less its mean. The score is then w (a
// corr(H) + (1 - a) corr(S)) + (1 - w) corr(grey), each the mean over its
// bands. `axes` (H) and `symmetry` (S) are the pipeline's images of the
// panorama whose grey levels are `grey`, all three the same size; the one a
// cue does not use may be empty.
inline void placeDescriptor(cv::InputArray axes, cv::InputArray symmetry, cv::InputArray grey,
                            cv::OutputArray descriptor, const LocalisationParams& params);

// The rows of a descriptor: bands, 2 x bands for multi, 3 x bands for multi
// with symmetry_cue both.
inline int descriptorRows(const LocalisationParams& params) {
    if (params.descriptor != PlaceDescriptor::Multi) return params.bands;
    return (params.symmetryCue == MultiCue::Both ? 3 : 2) * params.bands;
}

// The place map. Not thread-safe: one object per thread (const calls may run
// concurrently).
class PlaceMap : public cv::Algorithm {
public:
    using Params = LocalisationParams;

    static cv::Ptr<PlaceMap> create(const LocalisationParams& params = LocalisationParams(),
                                    const std::optional<MapSettings>& settings = std::nullopt);
    // A map saved by save(); an error naming the file for anything else.
    static cv::Ptr<PlaceMap> load(const std::string& path);

    // Adds a place: `descriptor` B x W CV_64F finite (B = params.bands;
    // every place the first one's W, W >= 3; fourier: W/2+1 >= K). Returns its index.
    virtual int add(cv::InputArray descriptor, const std::string& label,
                    const std::optional<PlacePose>& pose = std::nullopt) = 0;

    // The k (>= 1) best places for a descriptor of the map's shape, best
    // first (ties: smaller index); fewer when the map has fewer places (or
    // fewer candidates). An empty map is an error.
    virtual std::vector<PlaceMatch> locate(cv::InputArray descriptor, int k = 1) const = 0;

    // Every place's score and shift for a query (1 x N CV_64F each), no
    // coarse ranking: what locate ranks with candidates = 0.
    virtual void scores(cv::InputArray descriptor, cv::OutputArray score, cv::OutputArray shift) const = 0;

    virtual int size() const = 0;
    virtual int width() const = 0;  // W; 0 while empty
    virtual std::string label(int index) const = 0;
    virtual std::optional<PlacePose> pose(int index) const = 0;
    virtual cv::Mat descriptor(int index) const = 0;  // a copy, as added

    virtual LocalisationParams getParams() const = 0;
    // The front end and pipeline the descriptors were made with, saved with
    // the map; none for a map made without (or loaded from map format 1).
    virtual std::optional<MapSettings> getSettings() const = 0;
    virtual void setSettings(const std::optional<MapSettings>& settings) = 0;  // validated first
    virtual void save(const std::string& path) const = 0;
};

}  // namespace dpsym

#include "detail/localisation_impl.hpp"

#endif
