// Ctrl-C during a long C++ call. Python runs its signal handlers only in the
// main thread and only with the GIL, so a call that keeps the calling thread
// busy in C++ cannot be interrupted. interruptible() runs the work on a
// helper thread instead, while the calling thread waits with the GIL
// released and, every 50 ms, runs the pending signal handlers; one that
// raises (SIGINT: KeyboardInterrupt) stops the work through a StopToken
// (dpsym/stop.hpp) and its exception is what the caller gets. Small work
// stays on the calling thread: a helper thread costs about 50 us a call.
#ifndef DPSYM_PY_INTERRUPT_HPP
#define DPSYM_PY_INTERRUPT_HPP

#include <Python.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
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

// f() on a helper thread that watches a StopToken, called without the GIL,
// when `cells` (dpsCellBound) reaches kInterruptibleCells; else f() here.
// Rethrows what f throws; after a signal handler raised, throws
// PythonErrorSet (its exception stands) once f has stopped.
template <class F>
void interruptible(double cells, F&& f) {
    if (cells < kInterruptibleCells) return f();
    const dpsym::StopToken stop;
    std::exception_ptr error;
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    std::thread worker([&] {
        try {
            const dpsym::StopScope scope(stop);
            f();
        } catch (...) {
            error = std::current_exception();
        }
        const std::lock_guard<std::mutex> lock(m);
        done = true;
        cv.notify_one();
    });
    bool interrupted = false;
    {
        std::unique_lock<std::mutex> lock(m);
        while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
            if (interrupted) continue;
            lock.unlock();  // the handler may run for a while
            interrupted = signalHandlerRaised();
            if (interrupted) stop.requestStop();
            lock.lock();
        }
    }
    worker.join();
    if (interrupted) throw PythonErrorSet();
    if (error) std::rethrow_exception(error);
}

}  // namespace dpsym_py

#endif
