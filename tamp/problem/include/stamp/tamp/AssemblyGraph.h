// SPDX-License-Identifier: BSD-3-Clause
// The assembly graph and the ordering heuristic of the paper (Sec. IV-D Eq. 6, Sec. V-A
// "Ordering Heuristic"): parts are nodes, edges join parts in contact in the goal configuration;
// a part is placeable (phi(o; O^{l-1}) <= 0) when it is connected to an already placed part or to
// the ground, and the heuristic prefers the placeable part with the most placed neighbours.
#pragma once

#include <stamp/tamp/Building.h>

#include <cstddef>
#include <vector>

namespace stamp::tamp
{
    /** \brief Which parts are placed: placed[id] (size = number of parts). */
    using PlacedSet = std::vector<bool>;

    /** \brief Tunables of the assembly graph (SI units). */
    struct AssemblyGraphOptions
    {
        /** Parts whose goal boxes are at most this far apart are neighbours (the authors' code uses
            5 cm; range >= 0). Only used when the building gives no edges. */
        double neighbourDistance{0.05};
        /** A part whose lowest goal point is at most this high touches the ground (m, >= 0). */
        double groundTolerance{0.005};
        /** Weight of the ground in h: the authors' code counts it as 3 neighbours (>= 0). */
        double groundWeight{3.0};
        /** Contact tolerance of isSupported (m, >= 0): 5 mm. */
        double supportTolerance{0.005};
    };

    /** \brief Assembly graph of a building, built once from the goal geometry (or from the
        building's given edges). Part ids are indices into Building::parts. */
    class AssemblyGraph
    {
    public:
        /** \param staticSupports boxes of static bodies parts may rest on (a stand, scaffolding):
            a part whose goal touches one from above counts as touching the ground. */
        explicit AssemblyGraph(const Building &building, const AssemblyGraphOptions &options = {},
                               const std::vector<OrientedBox> &staticSupports = {});

        std::size_t size() const { return neighbours_.size(); }
        const AssemblyGraphOptions &options() const { return options_; }

        /** Neighbours of a part, sorted by id. */
        const std::vector<std::size_t> &neighbours(std::size_t part) const { return neighbours_.at(part); }
        /** All edges (a < b), sorted. */
        std::vector<AssemblyEdge> edges() const;
        /** The part's lowest goal point is on the ground (within groundTolerance), or the part
            rests on one of the static supports. */
        bool touchesGround(std::size_t part) const { return onGround_.at(part); }

        /** An empty placed set of the right size. */
        PlacedSet nothingPlaced() const { return PlacedSet(size(), false); }

        /** phi of Eq. 6: the (unplaced) part is connected to a placed part or to the ground. */
        bool isPlaceable(std::size_t part, const PlacedSet &placed) const;

        /** h of Eq. 6, to maximise: number of placed neighbours, plus groundWeight when the part
            touches the ground (the paper minimises h; we return the count and sort descending). */
        double heuristic(std::size_t part, const PlacedSet &placed) const;

        /** The unplaced placeable parts, best first: h descending, ties by ascending id. */
        std::vector<std::size_t> nextParts(const PlacedSet &placed) const;

        /** Repeatedly places the first of nextParts(): the order the planner tries first (without
            backtracking). Shorter than size() when some part can never become placeable. */
        std::vector<std::size_t> greedyOrder() const;

        /** Structural check for the plan validator: the part rests on the ground, or on a placed
            neighbour below it, i.e. one within supportTolerance whose lowest point is lower than
            this part's lowest point by more than supportTolerance. For axis-aligned stacks this is
            "a placed part's top face touches this part's bottom face"; for inclined shell pieces
            (the pavilion) it means "leans on a lower placed piece". Parts beside it in the same
            course do not count. Candidates are the graph neighbours (given or computed); the
            contact is always measured on the goal geometry. */
        bool isSupported(std::size_t part, const PlacedSet &placed) const;

        /** isSupported, and every neighbour wholly under the part (its top at or below the
            part's bottom, in contact) is placed: a brick laid on one of its two supports
            overhangs the slot of the other, which could then only be filled by sliding a part
            in under it, touching it before its goal pose (wall m = 15 seed 3: brick_3_2 under
            brick_4_1, 0.1 mm from it 0.45 s before its place). Inclined pieces leaning on lower
            ones beside them need only one, as in isSupported. */
        bool allSupportsPlaced(std::size_t part, const PlacedSet &placed) const;

        /** Part b lies beside part a in the same course: their goal boxes span the same
            heights (lowest and highest points within supportTolerance). Neither holds the other
            up, so they may be placed in either order or at once. */
        bool isBeside(std::size_t a, std::size_t b) const;

        /** The parts beside \a part (isBeside) whose goal boxes touch its own (within
            supportTolerance): the ones it is set between in its course. Sorted by id. */
        std::vector<std::size_t> sideContacts(std::size_t part) const;
        /** Whether \a part can still be set into its goal with the parts \a inPlace (a subset of
            sideContacts) already there. Parts of a course abut, and only designed contacts may
            touch, and only in the last centimetres of a place (Problem::designedContactReach):
            so the part must come in from a side no placed neighbour is on, i.e. the horizontal
            directions from its goal centre to theirs must all lie within less than a half-turn
            (their largest angular gap exceeds pi + kOpenSideMargin). Two neighbours on opposite
            sides (a brick between two laid ones) close the slot for good. */
        bool hasOpenSide(std::size_t part, const std::vector<std::size_t> &inPlace) const;
        /** Whether the unplaced parts beside one another around \a part (its course: the parts
            reached from it through sideContacts) can all still be set in, one after another,
            with \a placed in place: repeatedly sets in a part that has an open side and leaves
            one to every unplaced part beside it (hasOpenSide). A run of a course between two laid
            parts cannot be: its last part is shut in, whatever the order. */
        bool courseStaysFillable(std::size_t part, const PlacedSet &placed) const;
        /** rad: how much more than a half-turn the free directions of hasOpenSide must span, so
            that a part between two neighbours that are almost opposite is not called open. */
        static constexpr double kOpenSideMargin = 0.05;
        /** Exact signed distance between two parts' goal boxes (computed on demand). */
        double goalDistance(std::size_t a, std::size_t b) const;

    private:
        void checkPlacedSet(const PlacedSet &placed) const;

        AssemblyGraphOptions options_;
        std::vector<OrientedBox> goals_;
        std::vector<std::vector<std::size_t>> neighbours_;
        std::vector<bool> onGround_;
        /** Per part the neighbours below it that it rests on (isSupported), and of them those
            wholly under it (allSupportsPlaced). */
        std::vector<std::vector<std::size_t>> supports_;
        std::vector<std::vector<std::size_t>> under_;
    };
}  // namespace stamp::tamp
