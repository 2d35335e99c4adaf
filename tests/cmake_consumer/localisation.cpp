// A place map from an installed dpsym: the symmetry signatures of a few
// synthetic panoramas as places, one of them turned by 90 columns located
// with its heading, through a saved and reloaded map file.
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>

#include <dpsym/dpsym.hpp>

int main() {
    const int W = 360, R = 48;
    dpsym::LocalisationParams lp;
    lp.descriptor = dpsym::PlaceDescriptor::Symmetry;
    lp.bands = 2;
    auto map = dpsym::PlaceMap::create(lp);
    auto pipeline = dpsym::SignaturePipeline::create();
    cv::RNG rng(1);
    cv::Mat turned;
    for (int i = 0; i < 4; ++i) {
        cv::Mat pano(R, W, CV_8U);
        rng.fill(pano, cv::RNG::UNIFORM, 0, 256);
        cv::Mat s, S, d;
        pipeline->compute(pano, s, S);
        dpsym::placeDescriptor(S, d, lp);
        map->add(d, "place" + std::to_string(i), dpsym::PlacePose{double(i), 0.0, 0.0});
        if (i == 2) {  // the robot turned: the panorama rolled by 90 columns
            turned.create(R, W, CV_8U);
            pano.colRange(0, W - 90).copyTo(turned.colRange(90, W));
            pano.colRange(W - 90, W).copyTo(turned.colRange(0, 90));
        }
    }
    const std::string path = "consumer_map.yml";
    map->save(path);
    auto back = dpsym::PlaceMap::load(path);
    cv::Mat s, S, q;
    pipeline->compute(turned, s, S);
    dpsym::placeDescriptor(S, q, lp);
    const std::vector<dpsym::PlaceMatch> m = back->locate(q, 2);
    if (m.empty() || m[0].label != "place2" || std::abs(m[0].shift - 90.0) > 1e-6 ||
        std::abs(m[0].heading + 90.0) > 1e-6 || !m[0].pose || m[0].pose->x != 2.0) {
        std::fprintf(stderr, "expected place2 at shift 90 (heading -90), got %s at %.3f (%.3f)\n",
                     m.empty() ? "nothing" : m[0].label.c_str(), m.empty() ? 0.0 : m[0].shift,
                     m.empty() ? 0.0 : m[0].heading);
        return 1;
    }
    std::printf("%s, score %.3f, shift %.2f columns, heading %.2f deg\n", m[0].label.c_str(), m[0].score,
                m[0].shift, m[0].heading);
    return 0;
}
