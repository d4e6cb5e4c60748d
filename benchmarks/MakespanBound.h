// SPDX-License-Identifier: BSD-3-Clause
// A lower bound on the makespan of every valid plan of an assembly problem (tracker issue 7: "a
// lower bound on makespan for each run and the ratio makespan / bound"; issue 25, item 4: one
// that knows the assembly order). It needs only the problem: the robots' kinematic chains,
// velocity limits and initial configurations, the parts' start and goal poses and the assembly
// graph's supports. The argument is in benchmarks/README.md ("Makespan lower bound"); the code
// comments say which fact of the plan validator each step uses.
//
// "Valid" means: passes tamp::validatePlan with the given ValidationOptions (per-joint velocity
// limits, a part moves only with its carrier's tool, the grasp touches the part, a robot holds
// one part at a time, every part ends at its goal, supported there) and respects the robots'
// capabilities. The makespan is taken to be at least the time every part comes to rest at its
// goal (the planner's makespan is the last task end, and a place task ends when its part is
// released at the goal). The validator knows no acceleration limits (the robot models have
// none), so every leg below is a distance over a speed bound.
//
// The assembly order (term (c), MakespanBound::chain). Write t_j for the time part j comes to
// rest at its goal (the validator's goalTime) in a plan whose parts each have one carrier from
// pick to place (no handover, no re-grasp), c_j = min_R (approach_R(j) + carry_R(j)) for a part
// that must be carried (0 for one already at its goal) and m_c for the robots that can pick and
// place. The validator guarantees:
//
//   (F1) t_j >= c_j.
//   (F2) A part not on the ground is supported when it reaches its goal: some s in Sup(j) (a
//        graph neighbour below j that alone supports it, AssemblyGraph::isSupported) rests at
//        its goal at t_j, so t_s <= t_j. Note "<=": the validator accepts a part and its
//        support reaching their goals at the same instant, and nothing else has to happen in
//        between when two different robots carry them. The upper part's carrier may fetch it
//        at any time and hold it a hair above its goal (a carried part at its goal pose does
//        not count as placed) while the support is brought in, e.g. from the side, and both are
//        released together. So a link of the chain costs nothing by itself: no pick -> carry ->
//        place -> clear cycle per course can be charged between different carriers.
//   (F3) One carrier R of a and b with t_a <= t_b: R holds one part at a time, so it picks b
//        after it released a, and
//            t_b >= max(L_a, approach_R(a) + carry_R(a)) + empty_R(a, b) + carry_R(b),
//        the cycle place a -> clear and travel empty to b's supply -> pick b -> carry -> place b.
//   (F4) Among m_c + 1 parts that must be carried two have the same carrier (pigeonhole).
//
// By (F2) every plan has, for each part j not on the ground, a support path
// j = p_0, p_1, ..., p_k with p_{i+1} in Sup(p_i), t_{p_k} <= ... <= t_{p_0}, that ends on the
// ground. Cut it at K = min(k, m_c) + 1 parts. With L_p any lower bound of t_p valid for every
// plan, the path gives
//   (Z)  t_j >= max_{i <= K-1} L_{p_i},                            (support placed no later)
//   (W)  if K = m_c + 1 and every p_i must be carried:
//        t_j >= min_{0 <= ib < ia <= m_c} max(L_{p_ib}, cycle(p_ia, p_ib)),
//        cycle(a, b) = min_R [max(L_a, approach_R(a) + carry_R(a)) + empty_R(a, b) + carry_R(b)],
//        since by (F4) some deeper p_ia and p_ib share a carrier and (F3) holds for them.
// The plan's own path is unknown, so
//   L_j = max(c_j, min over the cut support paths P from j of max(Z(P), W(P))),  L_j = c_j on
//   the ground, computed lowest part first (a support is lower by more than the support
//   tolerance, so the paths have no cycles), and chain = max_j L_j <= t_last <= makespan.
// (W) needs more parts in a support path than there are carriers: with m_c = 10 robots on a
// six-course wall it never applies, and (Z) alone is at most max_j c_j = (a).
#pragma once

#include <stamp/tamp/Plan.h>
#include <stamp/tamp/PlanValidator.h>
#include <stamp/tamp/Problem.h>

#include <cstddef>
#include <string>
#include <vector>

namespace stamp::benchmarks
{
    /** \brief What the bound assumes of the plans it bounds. */
    struct BoundOptions
    {
        /** The tolerances the plans pass (position / angle at mode switches, grasp, velocity
            slack, initial configuration); the bound gives all of them away. */
        tamp::ValidationOptions validation;
        /** >= 1: the longest robot trajectory has at most this many points. The validator lets
            every segment exceed the velocity limit by an absolute `velocitySlack` (1e-9), so a
            trajectory of N points may drift N times that beyond its limits; the bound gives that
            drift away for N = this. */
        std::size_t maxTrajectoryPoints{1000000};
        /** >= 1: steps of the support-path walk of (c) (see the file comment), all parts
            together. The parts still to do when they run out fall back to the one-step chain
            L_j = max(c_j, min_{s in Sup(j)} L_s), which is valid but ignores (W);
            MakespanBound::chainCapped says it happened. */
        std::size_t chainPathBudget{1000000};
    };

    /** \brief Per part: the terms the bound is made of (seconds, metres, m/s). */
    struct PartBound
    {
        double approach{0.0};    ///< earliest pick: min over pickers of the trip from the initial pose
        bool mustCarry{true};    ///< start and goal differ by more than 4 tolerances: it must be picked
        double carry{0.0};       ///< shortest pick-to-place time of one robot carrying it alone
        double firstPlace{0.0};  ///< earliest place by one carrier: min over robots of approach + carry
        double distance{0.0};    ///< |goal - start| of the part's origin
        double partSpeed{0.0};   ///< fastest speed of the held part's origin over the carriers
        double chain{0.0};       ///< L_j of (c): earliest rest at the goal, support chains counted
    };

    /** \brief The bound and its terms. A plan is summarized by its extra phases: the phases of
        its parts beyond the three of one carry (rest at the start, carried, rest at the goal). With
        none, every part that must move has one carrier from pick to place; a handover adds one
        phase, a part put down and picked again two. */
    struct MakespanBound
    {
        std::vector<PartBound> parts;
        /** (a) max over the parts that must be carried of firstPlace: each is placed by the makespan. */
        double single{0.0};
        /** min-cost assignment of each part's empty trip before its pick: from its carrier's
            initial pose (each robot's once) or from the goal of another part (each goal once). */
        double emptyTrips{0.0};
        /** (b) (sum of carries + emptyTrips) / carriers: the robots' work shared evenly. */
        double workShare{0.0};
        std::size_t carriers{0};        ///< robots that can pick and place (carry a part alone)
        std::size_t holders{0};         ///< robots that can hold a part at all (pick, place or handover)
        double toolSpeed{0.0};          ///< m/s, the fastest empty tool over the robots (for the log)
        double positionTolerance{0.0};  ///< m, the validator's, per phase change
        bool oneCarrierPossible{true};  ///< every part has a robot that can pick and place it
        /** (c) max over parts of L_j (file comment): the support chains, one carrier per part. */
        double chain{0.0};
        std::size_t chainWindow{0};  ///< m_c + 1: the parts of a path (W) needs
        bool chainCapped{false};     ///< the walk ran out of BoundOptions::chainPathBudget
        std::size_t chainSteps{0};   ///< steps of the support-path walk taken
        /** Sup(j) of (F2): the neighbours that alone support part j (empty on the ground). */
        std::vector<std::vector<std::size_t>> supports;

        /** (a') max over parts of approach + (distance - jumps) / partSpeed, any number of
            carriers (jumps: the position tolerance at each of the part's phase changes). */
        double singleShared(std::size_t extraPhases) const;
        /** (b') sum over parts of (distance - jumps) / partSpeed, over the holders. */
        double carryShare(std::size_t extraPhases) const;
        /** The bound without the assembly order (the bound before issue 25): max((a), (b),
            (a'), (b')) for a plan without extra phases, max((a'), (b')) with. */
        double orderFree(std::size_t extraPhases) const;
        /** The bound for a plan with \a extraPhases extra phases (tamp's plans: one per
            handover): max(orderFree, (c)) without, orderFree with ((c) needs one carrier per part). */
        double value(std::size_t extraPhases) const;
    };

    /** \brief The bound for \a problem (benchmarks/README.md, "Makespan lower bound"). */
    MakespanBound makespanLowerBound(const tamp::Problem &problem, const BoundOptions &options = {});

    /** \brief The phases of \a plan's parts beyond three each (rest, carried, rest), summed. */
    std::size_t extraPhases(const tamp::Plan &plan);

    /** \brief Upper bound (m/s) on the speed of any point within \a extra of the tool origin of
        \a endEffector, over all configurations and joint velocities within the limits. */
    double toolSpeedBound(const scene::RobotModel &model, const std::string &endEffector, double extra);

    /** \brief Lower bound (s) on the time a planar base with the per-axis speed limits \a v
        needs to move its coordinates by some vector of the set {d + a_box + disc(r)}: a
        rectangle of half sizes \a a around \a d, grown by a disc of radius \a r. The validator
        limits each prismatic joint on its own, so the time is a max over the axes, not the
        Euclidean length over one speed. */
    double baseTravelTime(const Eigen::Vector2d &d, const Eigen::Vector2d &a, double r, const Eigen::Vector2d &v);

    /** \brief The previous bound (every leg at the tool-speed bound from the part origins; see
        benchmarks/README.md), kept as the reference the tests compare the new one with. */
    double speedOnlyBound(const tamp::Problem &problem, bool handovers);
}  // namespace stamp::benchmarks
