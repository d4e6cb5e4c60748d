// SPDX-License-Identifier: BSD-3-Clause
// A fixed team of threads that run one short job together, for the collision checks of one
// motion or one trajectory split among the planner's copies of the scene.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace stamp::tamp::detail
{
    /** \brief size() workers: worker 0 is the thread that calls run(), the others are threads
        of the pool. run(job) calls job(0) on the calling thread and job(w) on every pool thread
        w that is ready to join before job(0) has returned, concurrently, and returns when all
        of these calls have returned (an exception thrown by a job is rethrown by run()). A job
        must therefore share its work out dynamically (each call takes the next piece until
        none is left): a pool thread that comes late, or not at all (the machine busy with
        other work), leaves its share to the others instead of holding them up.

        The jobs are short (tens to hundreds of microseconds: the states of one motion), so a
        pool thread waits for the next one spinning for a while before it sleeps: waking a
        sleeping thread costs about as much as a short job. Not reentrant; run() from one thread
        only. */
    class WorkerPool
    {
    public:
        /** \a workers <= 1: no threads, run() calls job(0) itself. */
        explicit WorkerPool(unsigned int workers);
        ~WorkerPool();
        WorkerPool(const WorkerPool &) = delete;
        WorkerPool &operator=(const WorkerPool &) = delete;

        unsigned int size() const { return static_cast<unsigned int>(threads_.size()) + 1u; }
        void run(const std::function<void(unsigned int)> &job);

    private:
        void work(unsigned int w);

        std::vector<std::thread> threads_;
        std::mutex mutex_;
        std::condition_variable wake_;
        std::atomic<std::uint64_t> generation_{0};  // one per run()
        // The current run: the pool threads in its job, and kClosed once job(0) has returned
        // (a pool thread joins only before that).
        static constexpr std::uint32_t kClosed = 1u << 31;
        std::atomic<std::uint32_t> joined_{kClosed};
        std::atomic<bool> stopping_{false};
        const std::function<void(unsigned int)> *job_{nullptr};
        std::exception_ptr failure_;  // the first exception of a pool thread's job
    };
}  // namespace stamp::tamp::detail
