// SPDX-License-Identifier: BSD-3-Clause
// Small helpers the benchmark programs share: CPU clocks and a quantile of measured values.
#pragma once
#include <algorithm>
#include <cstddef>
#include <ctime>
#include <vector>

namespace stamp::benchmarks
{
    /** CPU seconds of the calling thread (CLOCK_THREAD_CPUTIME_ID). */
    inline double threadCpuSeconds()
    {
        timespec now{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
        return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
    }

    /** CPU seconds of the whole process (CLOCK_PROCESS_CPUTIME_ID). */
    inline double processCpuSeconds()
    {
        timespec now{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
        return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
    }

    /** The q-quantile (q in [0, 1]) of \a values as the nearest rank: the element at index
        round(q (n - 1)) of the sorted values; 0 for none. */
    inline double quantile(std::vector<double> values, double q)
    {
        if (values.empty())
            return 0.0;
        std::sort(values.begin(), values.end());
        const auto i = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
        return values[std::min(i, values.size() - 1)];
    }
}  // namespace stamp::benchmarks
