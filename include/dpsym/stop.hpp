// Stopping a long computation early: Ctrl-C, a shutdown, a deadline.
//
//   dpsym::StopToken stop;                 // shared with whoever may stop the work
//   std::thread t([&] {
//       dpsym::StopScope scope(stop);      // this thread's dpsym calls watch `stop`
//       dpsym::computeSymmetry(img, S, p); // throws dpsym::Stopped after requestStop()
//   });
//   stop.requestStop();                    // from any thread, or a signal handler
//
// DPS polls the token inside its kernels (every pixel block, and every 64
// steps of a growing search space), on every thread of its parallel loop, so
// even one pixel with a huge radius stops within milliseconds. What the
// stopped call was writing is left unspecified; nothing else is touched.
// Everything that runs DPS (pipelines, motion, place maps) stops through it.
#ifndef DPSYM_STOP_HPP
#define DPSYM_STOP_HPP

#include <atomic>
#include <memory>

#include <opencv2/core.hpp>

namespace dpsym {

// requestStop() is a single lock-free store, so a signal handler may call it.
static_assert(std::atomic<bool>::is_always_lock_free, "a stop request must be async-signal-safe");

// A stop request, shared by its copies.
class StopToken {
public:
    StopToken() : state_(std::make_shared<std::atomic<bool>>(false)) {}
    void requestStop() const noexcept { state_->store(true, std::memory_order_relaxed); }
    bool stopRequested() const noexcept { return state_->load(std::memory_order_relaxed); }
    // Clears the request, for the next computation.
    void reset() const noexcept { state_->store(false, std::memory_order_relaxed); }

private:
    friend class StopScope;
    std::shared_ptr<std::atomic<bool>> state_;
};

// What a stopped computation throws: a cv::Exception (code StsError), so
// existing handlers still catch it, and a type of its own to tell it apart.
class Stopped : public cv::Exception {
public:
    Stopped(const cv::String& func, const cv::String& file, int line)
        : cv::Exception(cv::Error::StsError, "stopped: a stop was requested (dpsym::StopToken)", func, file, line) {}
};

namespace detail {
// The token of the innermost StopScope of this thread (null: none). A
// computation reads it once, in the calling thread, and hands it to its
// worker threads.
inline const std::atomic<bool>*& currentStop() {
    static thread_local const std::atomic<bool>* stop = nullptr;
    return stop;
}

inline bool stopRequested(const std::atomic<bool>* stop) {
    return stop && stop->load(std::memory_order_relaxed);
}

// Throws Stopped if `stop` was requested.
inline void throwIfStopped(const std::atomic<bool>* stop, const char* func) {
    if (stopRequested(stop)) throw Stopped(func, __FILE__, __LINE__);
}
}  // namespace detail

// While alive, dpsym computations started in this thread watch `token`.
// Scopes nest (the innermost counts); a scope ends in the thread it began in.
class StopScope {
public:
    explicit StopScope(const StopToken& token) : saved_(detail::currentStop()), state_(token.state_) {
        detail::currentStop() = state_.get();
    }
    ~StopScope() { detail::currentStop() = saved_; }
    StopScope(const StopScope&) = delete;
    StopScope& operator=(const StopScope&) = delete;

private:
    const std::atomic<bool>* saved_;
    std::shared_ptr<std::atomic<bool>> state_;  // keeps the token's state alive while in use
};

}  // namespace dpsym

#endif
