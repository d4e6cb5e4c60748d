// SPDX-License-Identifier: BSD-3-Clause
// The independent plan validator (tracker issue 5, "Independent plan validator"): takes a finished
// plan and checks it against the problem at a dense time step, without using anything the planner
// used to build it (no scene::Scene, no scene::Timeline; its own collision world and its own time
// evaluation). The planner runs it before it reports success; tests and the CLI use it too.
#pragma once

#include <stamp/tamp/Plan.h>
#include <stamp/tamp/Problem.h>

#include <cstddef>
#include <string>
#include <vector>

namespace stamp::tamp
{
    /** \brief Tolerances and resolution of validatePlan (SI units). Out-of-range values make
        validatePlan throw std::invalid_argument. */
    struct ValidationOptions
    {
        /** s, (0, inf): collisions are checked at least at every multiple of this step from 0 to
            the plan's end time, at every trajectory point and every phase start, and so often in
            between that no point of any robot (or what it holds) moves more than maxPointMotion
            from one checked time to the next. Between checked times nothing is stepped over:
            every pair closer than what its bodies can move is certified clear up to the next
            time or the interval is halved (see validatePlan, 4.). A smaller step only adds
            times. */
        double timeStep{0.01};
        /** m, (0, inf): the most any point of a robot's bodies (or of a part it holds) moves
            between two checked times, from the joints' travel and lever arms. The sweep is
            certified at any value; this only trades checked times against close pairs to
            measure. */
        double maxPointMotion{0.05};
        /** m, [0, 0.01]: bodies that may not touch collide when closer than this (designed
            contacts: when they overlap deeper than the contact tolerance minus this). The
            narrow phase's distances are trusted to 1e-4 m; the planner keeps 5e-4
            (PlannerOptions::clearance). */
        double clearance{1e-4};
        /** m, [0, inf): a part's position may jump by this much where its holder changes (pick,
            handover, place), and may be this far from its goal at the end. */
        double positionTolerance{1e-3};
        /** rad, [0, inf): the same for the part's orientation (angle of the relative rotation). */
        double angleTolerance{0.5 * 3.14159265358979323846 / 180.0};
        /** [0, inf): relative slack on the velocity limits: |dq_j| <= vmax_j * (1 + this) * dt
            + velocitySlack on every trajectory segment (rounding of retimed trajectories). */
        double velocityTolerance{1e-6};
        /** rad or m, [0, inf): absolute slack of the same test, so that segments of (nearly) zero
            duration are judged by the size of their jump rather than by dividing rounding
            errors by tiny times. */
        double velocitySlack{1e-9};
        /** rad or m, [0, inf): joint positions may exceed their limits by this much. */
        double jointLimitTolerance{1e-6};
        /** rad or m, [0, inf): a trajectory's first point may differ from the robot's initial
            configuration by this much (max norm). */
        double configurationTolerance{1e-6};
        /** m, [0, inf): at a pick or handover the tool origin must lie on the part's true surface
            (vacuum) or inside or on it (two-finger) within this distance plus the problem's
            contact skin. */
        double graspTolerance{0.002};
        /** m, [0, inf): robot links closer than this to the ground slab at the initial
            configuration (wheels, a base, a mast foot) may touch the ground all the time. */
        double groundContactDistance{0.005};
        /** Check collisions (the dense sweep, by far the most expensive part). */
        bool checkCollisions{true};
        /** Report only the earliest violation (default) or collect all of them. When collecting,
            a colliding body pair is reported once, at the first checked time it collides. */
        bool collectAll{false};
        /** >= 1: with collectAll, stop after this many violations. */
        std::size_t maxViolations{100};
        /** [1, 64]: threads that share the collision sweep. It is cut at its base times into
            stretches, each swept in a collision world of its own thread from a full query. When
            no stretch finds a collision the report is the one of one thread (the same times
            checked, the same queries counted); otherwise the sweep is repeated on one thread,
            so every report is the one-thread report. */
        std::size_t threads{1};
    };

    /** \brief One thing wrong with a plan. */
    struct Violation
    {
        enum class Kind
        {
            Structure,      // sizes, missing or unordered data, bad indices, invalid problem
            JointLimit,     // a trajectory point outside the joint limits
            Velocity,       // a trajectory segment faster than the joint's velocity limit
            Discontinuity,  // a jump at zero time, non-finite positions, a wrong first point
            Collision,      // two bodies overlap that may not
            Teleport,       // a part's pose jumps where its holder changes or while it rests
            GraspDetached,  // at a pick / handover the tool does not touch the part
            NotAtGoal,      // a part does not end at its goal, or leaves it after reaching it
            Unsupported     // a part reaches its goal while nothing placed supports it (phi)
        };
        Kind kind{Kind::Structure};
        double time{0.0};  ///< s; when it happens (0 for timeless structure errors)
        /** What is wrong, e.g. "mm1/forearm" (robot link), "mm1/shoulder" (joint), "brick_07"
            (part), "ground" (static body); subjectB is the other body of a collision, or empty. */
        std::string subjectA;
        std::string subjectB;
        /** The offending number: penetration depth of a collision in the true shapes (the
            collision world's signed distance: separating axes for boxes, the support-function
            depth otherwise), a speed, a distance, a joint position, ... */
        double value{0.0};
        double limit{0.0};  ///< the bound it violates (a collision: its contact tolerance, 0 if none)
        /** Complete sentence with time, bodies and numbers, e.g. "t = 12.340 s: collision between
            robot 'mm1' link 'forearm' and part 'brick_07' (depth 0.012 m)". */
        std::string message;
    };

    /** \brief Name of a violation kind ("collision", "velocity", ...). */
    const char *toString(Violation::Kind kind);

    /** \brief Result of validatePlan. */
    struct ValidationReport
    {
        bool ok{true};
        /** Earliest first (by time; at equal times structure before limits before parts before
            collisions). Without collectAll at most one. */
        std::vector<Violation> violations;
        std::size_t timesChecked{0};      ///< times at which the scene was evaluated for collisions
        std::size_t collisionQueries{0};  ///< broad-phase queries of the collision world
        /** Threads the collision sweep's report came from: 1, or ValidationOptions::threads when
            its stretches found no collision (fewer for a short plan). */
        std::size_t sweepThreads{1};
        double seconds{0.0};  ///< wall-clock time of the validation

        /** One line: "plan valid (...)" or "plan invalid: <first message> (+n more)". */
        std::string summary() const;
    };

    /** \brief Checks a finished plan (see Plan) against its problem.

        1. Structure: the problem is valid (Problem::validate); one trajectory per robot with the
           model's dof, at least one point, the first at t = 0, strictly increasing finite times;
           one phase list per part, the first resting at the part's start pose from t <= 0, phase
           starts strictly increasing and finite, a carried phase naming an existing robot, no
           robot carrying two parts at once; tasks and placement order name existing robots and
           parts.
        2. Robots: the first point equals the initial configuration; every point within the joint
           limits; on every segment |dq_j| / dt <= vmax_j (the model's velocity limits);
           trajectories interpolate linearly, so they are continuous between points.
        3. Parts: at the start of every carried phase the part's pose just before (where it rested
           or where its previous carrier held it) equals the new carrier's X_world_tool(q(t)) *
           X_ee_part (else Teleport), and the tool touches the part (vacuum: tool origin on the
           true surface; two-finger: inside or on it, and the part's width along the finger axis
           within the opening; else GraspDetached); every resting phase starts where the part was
           just before (Teleport); the last phase rests at the goal (NotAtGoal); a part reaching
           its goal is supported there (AssemblyGraph::isSupported of assemblyGraph(problem), i.e.
           static bodies count as supports, with the parts resting at their goals at that time;
           else Unsupported) and never moves again (NotAtGoal).
        4. Collisions over the whole plan between all robot links, all parts in their true
           shapes (carried parts follow their carrier's tool) and static bodies including the
           ground slab (top face at z = 0). Allowed are only each robot's own excluded
           self-collision pairs (from the model), links touching the ground at the initial
           configuration against the ground, and a tool against the part it holds. Designed
           contacts (designedContacts: a part on its supports and beside its neighbours at its
           goal, on the ground where it is laid out) and a tool at a face it grasps (before the
           pick, after the release) may overlap by Problem::contactTolerance while within
           Problem::designedContactReach of those poses; every other pair is a collision when
           closer than ValidationOptions::clearance.
           The sweep cannot step over a collision: between two checked times (see
           ValidationOptions::timeStep, maxPointMotion) each body moves at most
           sum_j rho_j |dq_j| (rho_j: the reach of the geometry below joint j from its axis), so
           a pair whose signed distance exceeds what its bodies can move is clear until the next
           time; closer pairs make the sweep halve the interval ahead until they are (pairs
           moving less than 2e-5 m are not split further; distances are trusted to 1e-4 m).
           Each robot or part is queried at the times it has moved or will move before the next
           one; everything is queried once at t = 0.

        The validator builds its own collision world from the problem, so it costs a few tens of
        ms of setup plus the sweep. An ill-formed problem or plan is a Structure violation, not
        an exception.
        \throws std::invalid_argument for options out of range (see ValidationOptions). */
    ValidationReport validatePlan(const Problem &problem, const Plan &plan, const ValidationOptions &options = {});
}  // namespace stamp::tamp
