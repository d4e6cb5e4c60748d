// SPDX-License-Identifier: BSD-3-Clause
#include "WorkerPool.h"

#include <chrono>

namespace stamp::tamp::detail
{
    namespace
    {
        // How long a pool thread spins for the next job before it sleeps: ST-RRT's motion
        // checks come every few tens of microseconds while a search runs.
        constexpr std::chrono::microseconds kSpin{200};

        void relax()
        {
#if defined(__x86_64__) || defined(__i386__)
            __builtin_ia32_pause();
#else
            std::this_thread::yield();
#endif
        }
    }  // namespace

    WorkerPool::WorkerPool(unsigned int workers)
    {
        for (unsigned int w = 1; w < workers; ++w)
            threads_.emplace_back([this, w] { work(w); });
    }

    WorkerPool::~WorkerPool()
    {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stopping_.store(true);
        }
        wake_.notify_all();
        for (std::thread &thread : threads_)
            thread.join();
    }

    void WorkerPool::run(const std::function<void(unsigned int)> &job)
    {
        if (threads_.empty())
        {
            job(0);
            return;
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            job_ = &job;
            failure_ = nullptr;
            joined_.store(0, std::memory_order_release);
            generation_.fetch_add(1, std::memory_order_release);
        }
        wake_.notify_all();
        std::exception_ptr own;
        try
        {
            job(0);
        }
        catch (...)
        {
            own = std::current_exception();
        }
        // No pool thread joins from here on; wait for those that did.
        joined_.fetch_or(kClosed, std::memory_order_acq_rel);
        for (unsigned int spins = 0; (joined_.load(std::memory_order_acquire) & ~kClosed) != 0; ++spins)
            if (spins < 4096)
                relax();
            else
                std::this_thread::yield();
        if (own)
            std::rethrow_exception(own);
        if (failure_)
            std::rethrow_exception(failure_);
    }

    void WorkerPool::work(unsigned int w)
    {
        std::uint64_t seen = 0;
        while (true)
        {
            const auto spinUntil = std::chrono::steady_clock::now() + kSpin;
            unsigned int spins = 0;
            while (generation_.load(std::memory_order_acquire) == seen && !stopping_.load(std::memory_order_relaxed))
            {
                relax();
                if (++spins % 64 == 0 && std::chrono::steady_clock::now() > spinUntil)
                {
                    std::unique_lock<std::mutex> lock(mutex_);
                    wake_.wait(lock, [&] { return generation_.load() != seen || stopping_.load(); });
                }
            }
            if (stopping_.load())
                return;
            seen = generation_.load(std::memory_order_acquire);
            // Join the run unless its job(0) has already returned.
            std::uint32_t state = joined_.load(std::memory_order_acquire);
            bool in = false;
            while ((state & kClosed) == 0 && !in)
                in = joined_.compare_exchange_weak(state, state + 1, std::memory_order_acq_rel);
            if (!in)
                continue;
            // The run joined may be a later one than `seen` (the one seen closed, the next
            // opened meanwhile); it cannot move on while this thread is in it.
            seen = generation_.load(std::memory_order_acquire);
            try
            {
                (*job_)(w);
            }
            catch (...)
            {
                std::lock_guard<std::mutex> lock(mutex_);
                if (!failure_)
                    failure_ = std::current_exception();
            }
            joined_.fetch_sub(1, std::memory_order_acq_rel);
        }
    }
}  // namespace stamp::tamp::detail
