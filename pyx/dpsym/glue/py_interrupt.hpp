// Ctrl-C during a long C++ call. Python runs its signal handlers only in the
// main thread and only with the GIL, so a call that keeps the calling thread
// busy in C++ cannot be interrupted. interruptible() runs the work on a
// helper thread instead, while the calling thread waits with the GIL
// released and, every 50 ms, runs the pending signal handlers; one that
// raises (SIGINT: KeyboardInterrupt) stops the work through a StopToken
// (dpsym/stop.hpp) and its exception is what the caller gets.
//
// Each calling thread keeps one helper thread for its lifetime: a new thread
// per call cost about 50 us, and OpenCV keeps about 1 KB for every thread
// that ever ran its parallel code (x86_64: +2.3-2.6 MB over 3000 calls, where
// one helper stays flat). Small work stays on the calling thread anyway.
#ifndef DPSYM_PY_INTERRUPT_HPP
#define DPSYM_PY_INTERRUPT_HPP

#include <Python.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>

#include <dpsym/stop.hpp>
#include <dpsym/symmetry.hpp>

#include "py_errors.hpp"

namespace dpsym_py {

// Runs the pending Python signal handlers; true when one raised (the
// exception is left set). Called without the GIL.
inline bool signalHandlerRaised() {
    const PyGILState_STATE g = PyGILState_Ensure();
    const bool raised = PyErr_CheckSignals() != 0;
    PyGILState_Release(g);
    return raised;
}

// The most cells DPS of a rows x cols image can visit: per pixel (n+1)(2b+1)
// under band(b), else (n+1)^2, n the largest effective radius.
inline double dpsCellBound(const dpsym::SymmetryParams& p, int rows, int cols) {
    const bool vertical = p.orientation == dpsym::Orientation::Vertical;
    const int W = vertical ? cols : rows;
    const double n = std::max(dpsym::detail::maxEffectiveRadius(p, W), 0) + 1.0;
    const double perPixel = p.mask == dpsym::MaskType::Band ? n * std::min(2.0 * p.band + 1.0, n) : n * n;
    return static_cast<double>(rows) * cols * perPixel;
}

// Work below this many cells runs on the calling thread, uninterruptible: at
// most about 2 ms on the AVX2 kernel and 150 ms on the scalar one (x86_64).
constexpr double kInterruptibleCells = 1e7;

// A thread that runs one job at a time for its owner thread.
class HelperThread {
public:
    HelperThread() : thread_([this] { serve(); }) {}
    ~HelperThread() {
        {
            const std::lock_guard<std::mutex> lock(m_);
            quit_ = true;
        }
        cv_.notify_all();
        thread_.join();
    }
    HelperThread(const HelperThread&) = delete;
    HelperThread& operator=(const HelperThread&) = delete;

    // Runs job() there (it must not throw); while waiting, wait() every 50 ms.
    template <class Wait>
    void run(const std::function<void()>& job, Wait&& wait) {
        std::unique_lock<std::mutex> lock(m_);
        job_ = &job;
        const std::uint64_t mine = ++submitted_;
        cv_.notify_all();
        while (!cv_.wait_for(lock, std::chrono::milliseconds(50), [&] { return finished_ == mine; })) {
            lock.unlock();  // the signal handlers may run for a while
            wait();
            lock.lock();
        }
        job_ = nullptr;
    }

private:
    void serve() {
        std::unique_lock<std::mutex> lock(m_);
        for (;;) {
            cv_.wait(lock, [&] { return quit_ || finished_ != submitted_; });
            if (quit_) return;
            const std::function<void()>* job = job_;
            lock.unlock();
            (*job)();
            lock.lock();
            finished_ = submitted_;
            cv_.notify_all();
        }
    }

    std::mutex m_;
    std::condition_variable cv_;
    const std::function<void()>* job_ = nullptr;
    std::uint64_t submitted_ = 0, finished_ = 0;
    bool quit_ = false;
    std::thread thread_;  // last: starts once the state above exists
};

// This thread's helper, made on first use and joined when this thread ends.
// In a child forked from this process the helper's thread does not exist:
// that object is abandoned (never joined) and a new one made.
inline HelperThread& helperThread() {
    thread_local std::unique_ptr<HelperThread> helper;
    thread_local pid_t owner = 0;
    if (helper && owner != getpid()) (void)helper.release();
    if (!helper) {
        helper = std::make_unique<HelperThread>();
        owner = getpid();
    }
    return *helper;
}

// f() on this thread's helper thread, watching a StopToken, when `cells`
// (dpsCellBound) reaches kInterruptibleCells; else f() here. Called without
// the GIL. Rethrows what f throws; after a signal handler raised, throws
// PythonErrorSet (its exception stands) once f has stopped.
template <class F>
void interruptible(double cells, F&& f) {
    if (cells < kInterruptibleCells) return f();
    const dpsym::StopToken stop;
    std::exception_ptr error;
    const std::function<void()> job = [&] {
        try {
            const dpsym::StopScope scope(stop);
            f();
        } catch (...) {
            error = std::current_exception();
        }
    };
    bool interrupted = false;
    helperThread().run(job, [&] {
        if (!interrupted && signalHandlerRaised()) {
            interrupted = true;
            stop.requestStop();
        }
    });
    if (interrupted) throw PythonErrorSet();
    if (error) std::rethrow_exception(error);
}

}  // namespace dpsym_py

#endif
