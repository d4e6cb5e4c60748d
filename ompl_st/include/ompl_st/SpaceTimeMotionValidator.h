// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>

#include "ompl_st/SpaceTimeStateSpace.h"

namespace ompl_st
{
    /** \brief Motion validation in space-time.

        A motion (q_a, t_a) -> (q_b, t_b) is valid only if
          1. time does not go backwards (t_b > t_a, or t_b == t_a with q_a == q_b),
          2. every velocity limit of the SpaceTimeStateSpace holds (isReachable()),
          3. interpolated states are valid, checked at a spatial resolution (the space's longest valid
             segment, as for ordinary OMPL motions) *and* a time resolution, because obstacles move
             while a robot waits in place.

        The default time resolution is the spatial resolution divided by the (smallest) velocity
        limit, i.e. the time a robot needs to cross one spatial segment at full speed.
        Both checkMotion() overloads are implemented; the lastValid one reports the last valid state
        and its fraction along the motion (ompl::tools::Benchmark and path simplifiers need it).
    */
    class SpaceTimeMotionValidator : public ompl::base::MotionValidator
    {
    public:
        explicit SpaceTimeMotionValidator(const ompl::base::SpaceInformationPtr &si);
        explicit SpaceTimeMotionValidator(ompl::base::SpaceInformation *si);

        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2) const override;
        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2,
                         std::pair<ompl::base::State *, double> &lastValid) const override;

        /** \brief Largest time step between two checked states; <= 0 restores the default. */
        void setTimeResolution(double dt);
        double getTimeResolution() const;

        /** \brief Number of interpolation segments used to check the motion a -> b. */
        unsigned int segmentCount(const ompl::base::State *a, const ompl::base::State *b) const;

    private:
        void init();
        const SpaceTimeStateSpace *stSpace_{nullptr};
        double timeResolution_{0.0};  // 0: default
    };
}  // namespace ompl_st
