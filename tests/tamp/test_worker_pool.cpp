// SPDX-License-Identifier: BSD-3-Clause
// detail::WorkerPool: every piece of a shared job done exactly once, by whoever joins; the
// calling thread is worker 0; exceptions reach the caller.
#include "WorkerPool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

using stamp::tamp::detail::WorkerPool;

TEST(WorkerPool, EveryPieceOnceWhoeverJoins)
{
    for (unsigned int workers : {1u, 2u, 4u})
    {
        WorkerPool pool(workers);
        EXPECT_EQ(pool.size(), workers);
        for (int run = 0; run < 200; ++run)
        {
            constexpr std::size_t kPieces = 97;
            std::vector<std::atomic<int>> done(kPieces);
            std::atomic<std::size_t> next{0};
            std::vector<std::atomic<int>> calls(workers);
            const std::thread::id caller = std::this_thread::get_id();
            std::atomic<bool> zeroOnCaller{false};
            pool.run([&](unsigned int w) {
                ASSERT_LT(w, workers);
                ++calls[w];
                if (w == 0)
                    zeroOnCaller = std::this_thread::get_id() == caller;
                for (std::size_t k = next++; k < kPieces; k = next++)
                    ++done[k];
            });
            for (std::size_t k = 0; k < kPieces; ++k)
                ASSERT_EQ(done[k].load(), 1) << "piece " << k << " of run " << run;
            EXPECT_TRUE(zeroOnCaller.load());
            EXPECT_EQ(calls[0].load(), 1);
            for (unsigned int w = 1; w < workers; ++w)
                EXPECT_LE(calls[w].load(), 1);
        }
    }
}

TEST(WorkerPool, PoolThreadsTakePartInLongJobs)
{
    // A job that waits until another worker has joined (bounded, so the test cannot hang): the
    // pool's threads do join a run that lasts.
    WorkerPool pool(2);
    std::atomic<bool> helped{false};
    pool.run([&](unsigned int w) {
        if (w != 0)
        {
            helped = true;
            return;
        }
        for (int i = 0; i < 2000 && !helped; ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
    EXPECT_TRUE(helped.load());
}

TEST(WorkerPool, AnExceptionReachesTheCaller)
{
    WorkerPool pool(2);
    EXPECT_THROW(pool.run([](unsigned int w) {
        if (w == 0)
            throw std::runtime_error("worker 0");
    }),
                 std::runtime_error);
    // The pool still works after it.
    std::atomic<int> calls{0};
    pool.run([&](unsigned int) { ++calls; });
    EXPECT_GE(calls.load(), 1);
}
