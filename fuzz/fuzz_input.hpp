// Reading a fuzzer's bytes as typed values: every harness takes its shapes,
// types and parameters from the front of the input and its pixels from the
// rest, so any byte string is a valid call (mostly refused, sometimes run).
#ifndef DPSYM_FUZZ_INPUT_HPP
#define DPSYM_FUZZ_INPUT_HPP

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include <opencv2/core.hpp>

struct FuzzInput {
    const uint8_t* data;
    size_t size;

    uint8_t byte() {
        if (!size) return 0;
        --size;
        return *data++;
    }
    // An integer in [lo, hi].
    int range(int lo, int hi) {
        const unsigned span = static_cast<unsigned>(hi - lo) + 1u;
        unsigned v = byte();
        if (span > 256) v = (v << 8) | byte();
        return lo + static_cast<int>(v % span);
    }
    // A double from 8 bytes (any bit pattern: NaN, infinities, subnormals).
    double anyDouble() {
        uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits = (bits << 8) | byte();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return d;
    }
    // Mostly ordinary values, sometimes any double.
    double number(double scale) {
        const uint8_t kind = byte();
        if (kind < 200) return scale * byte() / 255.0;
        if (kind < 230) return -scale * byte() / 255.0;
        return anyDouble();
    }
    // A rows x cols image of `type`, its pixels the next bytes (zeros after the end).
    cv::Mat image(int rows, int cols, int type) {
        cv::Mat m(rows, cols, type, cv::Scalar::all(0));
        const size_t n = std::min(size, m.total() * m.elemSize());
        if (n) std::memcpy(m.data, data, n);  // an empty Mat has no data pointer
        data += n;
        size -= n;
        return m;
    }
    std::string rest() {
        std::string s(reinterpret_cast<const char*>(data), size);
        size = 0;
        return s;
    }
};

// The depths dpsym takes, and a few it refuses.
inline int fuzzDepth(FuzzInput& in) {
    static const int depths[] = {CV_8U, CV_16U, CV_32F, CV_8U, CV_16U, CV_32F, CV_64F, CV_8S, CV_16S, CV_32S};
    return depths[in.range(0, 9)];
}

#endif
