// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ompl/base/StateSpace.h>
#include <ompl/base/spaces/TimeStateSpace.h>

#include <memory>
#include <vector>

namespace ompl_st
{
    /** \brief Space-time: any OMPL state space Q (subspace 0) times time T (subspace 1,
        ompl::base::TimeStateSpace), the space Y = Q x T of the paper's Sec. IV-C.

        With a ScopedState over this space, indices [0..n-1] are the spatial values and [n] is time.

        Velocity limits are given either as one scalar bound on d_Q / dt (any space Q) or as one bound
        per dimension (joint) of Q, in which case Q must be made of real-valued coordinates: a
        RealVectorStateSpace, an SO2StateSpace (angles, wrapped) or compounds of these (e.g. SE2).

        distance() implements the paper's Eq. 5, a *directed* quasi-metric:
            d(y_a, y_b) = lambda * d_Q(q_a, q_b) + (1 - lambda) * (t_b - t_a)
        when t_b > t_a and (q_a -> q_b) is possible within t_b - t_a under the velocity limits,
        +infinity otherwise (also for t_b == t_a unless q_a == q_b).

        Nearest neighbours with a directed distance: the finite values of d equal the symmetric
        metric lambda * d_Q + (1 - lambda) * |t_b - t_a| restricted to the reachability cone of y_a,
        so d(y_a, y_b) >= (1 - lambda) * |t_b - t_a|. ompl_st::STRRT keeps its tree vertices sorted by
        time and scans outward from the query's time, stopping once (1 - lambda) * |dt| alone exceeds
        the best distance found: exact (no approximation) and sub-linear in practice. Structures that
        need a true metric (GNAT, sqrtApprox) must not be used with distance(); use
        symmetricDistance() for them.
    */
    class SpaceTimeStateSpace : public ompl::base::CompoundStateSpace
    {
    public:
        /** \brief One scalar velocity limit on d_Q / dt.
            \throws ompl::Exception when \a space is null, \a vMax is not positive and finite or
            \a lambda is outside (0, 1]. */
        SpaceTimeStateSpace(const ompl::base::StateSpacePtr &space, double vMax, double lambda = 0.5);

        /** \brief One velocity limit per dimension of \a space (per joint).
            \throws ompl::Exception when \a space is null, the number of limits is not its
            dimension, a limit is not positive and finite, \a space is not made of real
            coordinates (RealVector, SO2 or compounds of these) or \a lambda is outside (0, 1]. */
        SpaceTimeStateSpace(const ompl::base::StateSpacePtr &space, std::vector<double> vMaxPerDimension,
                            double lambda = 0.5);

        ~SpaceTimeStateSpace() override = default;

        /** \brief Eq. 5 (directed, see the class documentation). */
        double distance(const ompl::base::State *a, const ompl::base::State *b) const override;

        /** \brief lambda * d_Q + (1 - lambda) * |t_b - t_a|: a true metric, a lower bound of finite
            values of distance(). */
        double symmetricDistance(const ompl::base::State *a, const ompl::base::State *b) const;

        /** \brief d_Q(q_a, q_b) between the spatial components. */
        double spaceDistance(const ompl::base::State *a, const ompl::base::State *b) const;

        /** \brief The minimal time to travel from the configuration of \a a to that of \a b under the
            velocity limits (time components ignored). */
        double minTravelTime(const ompl::base::State *a, const ompl::base::State *b) const;

        /** \brief The same on states of the spatial subspace. */
        double minTravelTimeSpatial(const ompl::base::State *qa, const ompl::base::State *qb) const;

        /** \brief True iff the motion a -> b goes forward in time (or stays if q_a == q_b) and respects
            every velocity limit, with a relative tolerance for round-off. */
        bool isReachable(const ompl::base::State *a, const ompl::base::State *b) const;

        /** \brief Absolute per-dimension differences |q_b - q_a| (angles wrapped); only available
            with per-dimension limits or a real-coordinate space (see hasPerDimensionDifferences()).
            \throws ompl::Exception when hasPerDimensionDifferences() is false. */
        void dimensionDifferences(const ompl::base::State *qa, const ompl::base::State *qb,
                                  std::vector<double> &out) const;
        bool hasPerDimensionDifferences() const { return !coordinateKinds_.empty(); }

        /** \brief Time of a space-time state. */
        static double getStateTime(const ompl::base::State *state);
        /** \brief Set the time of a space-time state. */
        static void setStateTime(ompl::base::State *state, double t);
        /** \brief The spatial component of a space-time state. */
        static ompl::base::State *getSpaceComponent(ompl::base::State *state);
        static const ompl::base::State *getSpaceComponent(const ompl::base::State *state);

        const ompl::base::StateSpacePtr &getSpaceComponentSpace() const { return getSubspace(0); }
        ompl::base::TimeStateSpace *getTimeComponentSpace() const;

        /** \brief Bound time to [tMin, tMax] (unbounded by default).
            \throws ompl::Exception unless tMin < tMax. */
        void setTimeBounds(double tMin, double tMax);
        bool isTimeBounded() const;
        double getMinTime() const;
        double getMaxTime() const;

        double getLambda() const { return lambda_; }
        /** \throws ompl::Exception when \a lambda is outside (0, 1]. */
        void setLambda(double lambda);

        /** \brief Scalar limit (if constructed with one); otherwise the smallest per-dimension limit. */
        double getVMax() const { return vMax_; }
        const std::vector<double> &getVMaxPerDimension() const { return vMaxPerDimension_; }
        bool hasPerDimensionLimits() const { return !vMaxPerDimension_.empty(); }

        /** \brief Spatial extent only: time may be unbounded. */
        double getMaximumExtent() const override;

        /** \brief Disables the symmetry / triangle-inequality checks of OMPL, which a directed
            distance cannot pass; all other checks run. */
        void sanityChecks(double zero, double eps, unsigned int flags) const override;
        void sanityChecks() const override;

    private:
        enum class CoordinateKind
        {
            Real,
            Angle
        };
        void collectCoordinateKinds(const ompl::base::StateSpace *space);
        void checkConstruction() const;

        double vMax_;
        std::vector<double> vMaxPerDimension_;
        double lambda_;
        std::vector<CoordinateKind> coordinateKinds_;  // one per dimension of Q (empty if unsupported)
    };

    using SpaceTimeStateSpacePtr = std::shared_ptr<SpaceTimeStateSpace>;
}  // namespace ompl_st
