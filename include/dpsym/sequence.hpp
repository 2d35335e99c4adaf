// Sequence matching along a route: a frame's place from the frames before
// it, not from its own scores alone (docs/localisation.md, "Sequence
// matching").
//
//   dpsym::SequenceParams p;                         // seqslam, length 10
//   auto matcher = dpsym::SequenceMatcher::create(map->size(), p);
//   for (each query frame) {
//       std::vector<double> scores = map->scores(descriptor);   // one per place, larger is better
//       cv::Mat values;                                           // 1 x places CV_64F
//       matcher->push(scores, values);
//       cv::Point best;
//       cv::minMaxLoc(values, nullptr, nullptr, nullptr, &best);  // best.x: the frame's place
//   }
//
// The contract: the map's places are in route order (place i + 1 recorded
// after place i), and a query is a sequence of frames along the same route,
// within the speed range given. push takes one frame's score of every place
// and returns every place's sequence value for the newest frame (larger is
// better); its arg-max is the frame's place. Each frame's scores are first
// normalised over the places to zero mean and unit standard deviation (the
// population's; a frame whose scores are all equal gives zeros), so that
// frames of different contrast weigh alike.
//
// - seqslam (Milford and Wyeth 2012, SeqSLAM, with that normalisation in place
//   of its local contrast enhancement): the value of place p is the best,
//   over `speeds` speeds v evenly spaced in [min_speed, max_speed] places per
//   frame (min_speed + i * (max_speed - min_speed) / (speeds - 1), the last
//   max_speed; one speed: their mean), of the mean normalised score along the
//   straight line through the last `length` frames that ends at p: frame t - k
//   at place p - floor(v k + 0.5), k = 0 .. n - 1 (n: length, or the frames
//   so far when fewer); a point outside the map counts as 0.
// - viterbi: the most likely path of a hidden Markov model over the places
//   (max-product, online): each frame the robot advances by -back to max_jump
//   places with equal probability 1 / (back + max_jump + 1), or jumps
//   anywhere with probability `teleport` (the transition's log-probability is
//   the larger of the two); the log-likelihood of a place is its normalised
//   score / temperature. The value of p is the log-probability of the best
//   path ending at p less the best of all (0 at the arg-max).
//
// Parameter file: the node "sequence".
#ifndef DPSYM_SEQUENCE_HPP
#define DPSYM_SEQUENCE_HPP

#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "params.hpp"

namespace dpsym {

enum class SequenceMethod {
    SeqSLAM,  // the best straight line through the last frames' scores
    Viterbi,  // the best path of a hidden Markov model over the places
};

namespace detail {
inline constexpr std::pair<SequenceMethod, const char*> kSequenceMethodNames[] = {
    {SequenceMethod::SeqSLAM, "seqslam"}, {SequenceMethod::Viterbi, "viterbi"}};
}  // namespace detail

struct SequenceParams {
    SequenceMethod method = SequenceMethod::SeqSLAM;
    int length = 10;         // seqslam: frames of a line
    double minSpeed = 0.5;   // seqslam: places per frame
    double maxSpeed = 2.0;
    int speeds = 7;
    int maxJump = 2;         // viterbi: places forward per frame at most
    int back = 0;            // viterbi: places backward per frame at most
    double temperature = 0.5;
    double teleport = 1e-3;  // viterbi: probability of a jump anywhere

    static constexpr const char* kTypeName = "SequenceParams";
    static constexpr const char* kNodeName = "sequence";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.method, "method", detail::kSequenceMethodNames,
          "seqslam: the best straight line through the last length frames over a range of speeds; viterbi: "
          "the best path of a hidden Markov model over the places");
        v(s.length, "length", accept::between(1, 10000), "seqslam: the frames of a line (the newest included)");
        v(s.minSpeed, "min_speed", accept::finite(),
          "seqslam: the slowest speed in places per frame (negative: the route walked backwards; within "
          "+-places)");
        v(s.maxSpeed, "max_speed", accept::finite(), "seqslam: the fastest speed in places per frame (>= min_speed)");
        v(s.speeds, "speeds", accept::between(1, 1000),
          "seqslam: speeds evenly spaced in [min_speed, max_speed] (1: their mean)");
        v(s.maxJump, "max_jump", accept::between(0, 1000), "viterbi: places forward a frame at most");
        v(s.back, "back", accept::between(0, 1000),
          "viterbi: places backward a frame at most (back + max_jump <= 1000)");
        v(s.temperature, "temperature", accept::above(0),
          "viterbi: a place's log-likelihood is its normalised score / temperature");
        v(s.teleport, "teleport", accept::aboveUpTo(0, 1),
          "viterbi: the probability of a jump to any place (a lost robot recovers); < 1");
    }
    void validate() const {
        validateFields(*this);
        if (minSpeed > maxSpeed)
            DPSYM_FAIL(cv::Error::StsBadArg, "min_speed (%g) must be <= max_speed (%g)", minSpeed, maxSpeed);
        if (back + maxJump > 1000)
            DPSYM_FAIL(cv::Error::StsOutOfRange, "back + max_jump must be <= 1000, got %d + %d", back, maxJump);
        if (!(teleport < 1)) DPSYM_FAIL(cv::Error::StsOutOfRange, "teleport must be in (0, 1), got %g", teleport);
    }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// Online sequence matching over a map of `places` places in route order.
// Not thread-safe: one object per route and thread.
class SequenceMatcher : public cv::Algorithm {
public:
    using Params = SequenceParams;

    // places >= 1; |min_speed| and |max_speed| at most places (validated with params).
    static cv::Ptr<SequenceMatcher> create(int places, const SequenceParams& params = SequenceParams());

    // One frame's score of every place (places finite values: a 1 x places or
    // places x 1 matrix of any depth, or a std::vector<double>); `values`
    // becomes the sequence value of every place for this frame, 1 x places
    // CV_64F. A bad input throws and leaves the matcher as it was.
    virtual void push(cv::InputArray scores, cv::OutputArray values) = 0;

    // Forgets every frame (a new route).
    virtual void reset() = 0;

    // The frames pushed since create or reset.
    virtual int frames() const = 0;
    virtual int places() const = 0;
    virtual SequenceParams getParams() const = 0;
};

}  // namespace dpsym

#include "detail/sequence_impl.hpp"

#endif
