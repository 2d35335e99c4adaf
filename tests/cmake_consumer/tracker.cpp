// The bearing tracker from an installed dpsym: needs OpenCV's video module
// (cv::KalmanFilter), which the dpsym::dpsym target brings.
#include <cmath>
#include <cstdio>

#include <dpsym/dpsym.hpp>

int main() {
    auto tracker = dpsym::BearingTracker::create();
    std::vector<dpsym::BearingTrack> tracks;
    // a target walking at 30 deg/s past the seam, 10 frames per second
    for (int i = 0; i < 30; ++i) {
        const double bearing = dpsym::wrapBearing(150.0 + 3.0 * i);
        tracks = tracker->update({{bearing, 1.0}}, 0.1);
    }
    if (tracks.size() != 1 || !tracks[0].confirmed || tracks[0].id != 1) {
        std::fprintf(stderr, "expected one confirmed track with id 1, got %zu\n", tracks.size());
        return 1;
    }
    const double expected = dpsym::wrapBearing(150.0 + 3.0 * 29);
    if (std::abs(dpsym::wrapBearing(tracks[0].bearing - expected)) > 1.0 || std::abs(tracks[0].velocity - 30.0) > 3.0) {
        std::fprintf(stderr, "track at %.3f deg, %.3f deg/s; expected %.3f, 30\n", tracks[0].bearing,
                     tracks[0].velocity, expected);
        return 1;
    }
    std::printf("track %d at %.2f deg, %.2f deg/s\n", tracks[0].id, tracks[0].bearing, tracks[0].velocity);
    return 0;
}
