// A user's program: plans a 1-D space-time problem with stamp's STRRT through the installed package.
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl_st/STRRT.h>
#include <ompl_st/SpaceTimeMotionValidator.h>
#include <ompl_st/TimedGoal.h>

#include <cmath>
#include <iostream>

namespace ob = ompl::base;

int main()
{
    auto line = std::make_shared<ob::RealVectorStateSpace>(1);
    line->setBounds(0.0, 1.0);
    auto space = std::make_shared<ompl_st::SpaceTimeStateSpace>(line, 0.2);
    space->setTimeBounds(0.0, 10.0);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([si](const ob::State *s) { return si->satisfiesBounds(s); });
    si->setMotionValidator(std::make_shared<ompl_st::SpaceTimeMotionValidator>(si));
    si->setup();

    ob::ScopedState<> start(space);
    start[0] = 0.0;
    start[1] = 0.0;
    auto goal = std::make_shared<ompl_st::TimedGoal>(si);
    goal->addConfiguration({1.0});
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->addStartState(start);
    pdef->setGoal(goal);

    auto planner = std::make_shared<ompl_st::STRRT>(si);
    planner->setProblemDefinition(pdef);
    planner->setup();
    const ob::PlannerStatus status = planner->solve(1.0);
    const double arrival = planner->getBestArrivalTime();
    std::cout << "status: " << status.asString() << ", arrival " << arrival << " s (optimum 5 s)" << std::endl;
    // The optimum is 1 m / 0.2 m/s = 5 s; anything solved must be no earlier than that.
    return status == ob::PlannerStatus::EXACT_SOLUTION && arrival >= 5.0 - 1e-9 && arrival <= 10.0 ? 0 : 1;
}
