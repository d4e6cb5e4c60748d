// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/scene/Timeline.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stamp::scene
{
    void interpolate(const Trajectory &trajectory, double t, Eigen::VectorXd &q)
    {
        const std::vector<double> &times = trajectory.times;
        if (t <= times.front())
        {
            q = trajectory.positions.front();
            return;
        }
        if (t >= times.back())
        {
            q = trajectory.positions.back();
            return;
        }
        // First point strictly after t: t lies in (times[i-1], times[i]].
        const std::size_t i = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
        const double s = (t - times[i - 1]) / (times[i] - times[i - 1]);
        q = (1.0 - s) * trajectory.positions[i - 1] + s * trajectory.positions[i];
    }

    namespace
    {
        std::string num(double v)
        {
            return std::to_string(v);
        }
    }  // namespace

    Timeline::Timeline(EndEffectorPoseFn X_world_ee) : X_world_ee_(std::move(X_world_ee)) {}

    void Timeline::setEndEffectorPoseFunction(EndEffectorPoseFn X_world_ee)
    {
        X_world_ee_ = std::move(X_world_ee);
    }

    void Timeline::setContinuityTolerance(double tolerance)
    {
        if (!std::isfinite(tolerance) || tolerance < 0.0)
            throw std::invalid_argument("Timeline::setContinuityTolerance: tolerance must be finite and >= 0");
        continuityTolerance_ = tolerance;
    }
    double Timeline::continuityTolerance() const
    {
        return continuityTolerance_;
    }

    std::size_t Timeline::addRobot(const std::string &name, const Eigen::VectorXd &q_initial)
    {
        if (name.empty() || findRobot(name) >= 0)
            throw std::invalid_argument("Timeline::addRobot: robot name '" + name + "' is empty or already used");
        if (!q_initial.allFinite())
            throw std::invalid_argument("Timeline::addRobot: initial configuration of '" + name + "' is not finite");
        RobotTrack track;
        track.name = name;
        track.dof = static_cast<std::size_t>(q_initial.size());
        track.times.push_back(0.0);
        track.positions.assign(q_initial.data(), q_initial.data() + q_initial.size());
        robots_.push_back(std::move(track));
        ++revision_;
        robots_.back().revision = revision_;
        return robots_.size() - 1;
    }

    std::size_t Timeline::addPart(const std::string &name, const Eigen::Isometry3d &X_world_part_start)
    {
        if (name.empty() || findPart(name) >= 0)
            throw std::invalid_argument("Timeline::addPart: part name '" + name + "' is empty or already used");
        PartTrack track;
        track.name = name;
        PartPhase start;
        start.start = 0.0;
        start.mode = PartPhase::Mode::Resting;
        start.X_world_part = X_world_part_start;
        track.phases.push_back(start);
        parts_.push_back(std::move(track));
        ++revision_;
        return parts_.size() - 1;
    }

    int Timeline::findRobot(const std::string &name) const
    {
        for (std::size_t r = 0; r < robots_.size(); ++r)
            if (robots_[r].name == name)
                return static_cast<int>(r);
        return -1;
    }

    int Timeline::findPart(const std::string &name) const
    {
        for (std::size_t p = 0; p < parts_.size(); ++p)
            if (parts_[p].name == name)
                return static_cast<int>(p);
        return -1;
    }

    std::size_t Timeline::numRobots() const
    {
        return robots_.size();
    }
    std::size_t Timeline::numParts() const
    {
        return parts_.size();
    }
    const std::string &Timeline::robotName(std::size_t r) const
    {
        return robot(r).name;
    }
    const std::string &Timeline::partName(std::size_t p) const
    {
        return part(p).name;
    }
    std::size_t Timeline::robotDof(std::size_t r) const
    {
        return robot(r).dof;
    }

    const Timeline::RobotTrack &Timeline::robot(std::size_t r) const
    {
        if (r >= robots_.size())
            throw std::out_of_range("Timeline: robot index " + std::to_string(r) + " out of range (" +
                                    std::to_string(robots_.size()) + " robots)");
        return robots_[r];
    }
    const Timeline::PartTrack &Timeline::part(std::size_t p) const
    {
        if (p >= parts_.size())
            throw std::out_of_range("Timeline: part index " + std::to_string(p) + " out of range (" +
                                    std::to_string(parts_.size()) + " parts)");
        return parts_[p];
    }

    double Timeline::plannedUntil(std::size_t r) const
    {
        return robot(r).times.back();
    }
    double Timeline::partPlannedUntil(std::size_t p) const
    {
        const PartTrack &track = part(p);
        return track.phases.size() > 1 ? track.phases.back().start : 0.0;
    }

    void Timeline::log(LogEntry::Kind kind, std::size_t index, std::size_t previousSize)
    {
        log_.push_back({kind, index, previousSize, nextSerial_++});
        ++revision_;
        if (kind == LogEntry::Kind::Robot)
            robots_[index].revision = revision_;
    }

    void Timeline::touchCarriers(std::size_t p, std::size_t from)
    {
        // The carrier of phase from - 1 too: its phase's end is phase from's start.
        const std::vector<PartPhase> &phases = parts_[p].phases;
        for (std::size_t i = from > 0 ? from - 1 : 0; i < phases.size(); ++i)
            if (phases[i].mode == PartPhase::Mode::Carried && phases[i].robot < robots_.size())
                robots_[phases[i].robot].revision = revision_;
    }

    void Timeline::appendTrajectory(std::size_t r, const std::vector<double> &times,
                                    const std::vector<Eigen::VectorXd> &positions)
    {
        const RobotTrack &track = robot(r);
        const std::string where = "Timeline::appendTrajectory(robot '" + track.name + "'): ";
        if (times.empty())
            throw std::invalid_argument(where + "empty trajectory");
        if (times.size() != positions.size())
            throw std::invalid_argument(where + std::to_string(times.size()) + " times but " +
                                        std::to_string(positions.size()) + " positions");
        const double T_r = track.times.back();
        for (std::size_t i = 0; i < times.size(); ++i)
        {
            if (!std::isfinite(times[i]))
                throw std::invalid_argument(where + "time " + std::to_string(i) + " is not finite");
            if (i > 0 && !(times[i] > times[i - 1]))
                throw std::invalid_argument(where + "times must increase strictly (point " + std::to_string(i) + ": " +
                                            num(times[i]) + " after " + num(times[i - 1]) + ")");
            if (static_cast<std::size_t>(positions[i].size()) != track.dof)
                throw std::invalid_argument(where + "point " + std::to_string(i) + " has " +
                                            std::to_string(positions[i].size()) + " values, robot has " +
                                            std::to_string(track.dof) + " joints");
            if (!positions[i].allFinite())
                throw std::invalid_argument(where + "point " + std::to_string(i) + " is not finite");
        }
        if (times[0] < T_r)
            throw std::invalid_argument(where + "starts at t = " + num(times[0]) +
                                        " s, before the robot's planned-until time T_r = " + num(T_r) + " s");
        const Eigen::Map<const Eigen::VectorXd> last(track.positions.data() + (track.times.size() - 1) * track.dof,
                                                     static_cast<Eigen::Index>(track.dof));
        const double jump = track.dof == 0 ? 0.0 : (positions[0] - last).cwiseAbs().maxCoeff();
        if (jump > continuityTolerance_)
            throw std::invalid_argument(where + "first point differs from the configuration at T_r by " + num(jump) +
                                        " (tolerance " + num(continuityTolerance_) + ")");

        RobotTrack &mutableTrack = robots_[r];
        log(LogEntry::Kind::Robot, r, mutableTrack.times.size());
        // A first point at T_r is the point the robot already has; keeping both would create a
        // zero-length segment.
        const std::size_t first = times[0] == T_r ? 1 : 0;
        mutableTrack.times.reserve(mutableTrack.times.size() + times.size() - first);
        mutableTrack.positions.reserve(mutableTrack.positions.size() + (times.size() - first) * track.dof);
        for (std::size_t i = first; i < times.size(); ++i)
        {
            mutableTrack.times.push_back(times[i]);
            mutableTrack.positions.insert(mutableTrack.positions.end(), positions[i].data(),
                                          positions[i].data() + positions[i].size());
        }
    }

    void Timeline::appendTrajectory(std::size_t r, const Trajectory &trajectory)
    {
        appendTrajectory(r, trajectory.times, trajectory.positions);
    }

    void Timeline::appendWait(std::size_t r, double t)
    {
        const RobotTrack &track = robot(r);
        if (!std::isfinite(t) || t < track.times.back())
            throw std::invalid_argument("Timeline::appendWait(robot '" + track.name + "'): t = " + num(t) +
                                        " s is before T_r = " + num(track.times.back()) + " s");
        if (t == track.times.back())
            return;
        RobotTrack &mutableTrack = robots_[r];
        log(LogEntry::Kind::Robot, r, mutableTrack.times.size());
        const std::size_t lastOffset = (mutableTrack.times.size() - 1) * track.dof;
        mutableTrack.times.push_back(t);
        for (std::size_t j = 0; j < track.dof; ++j)
            mutableTrack.positions.push_back(mutableTrack.positions[lastOffset + j]);
    }

    void Timeline::appendPhase(std::size_t p, const PartPhase &phase)
    {
        const PartTrack &track = part(p);
        if (!std::isfinite(phase.start))
            throw std::invalid_argument("Timeline: part '" + track.name + "': phase time is not finite");
        const double T_o = partPlannedUntil(p);
        if (phase.start < T_o)
            throw std::invalid_argument("Timeline: part '" + track.name + "': phase at t = " + num(phase.start) +
                                        " s is before the part's planned-until time T_o = " + num(T_o) + " s");
        log(LogEntry::Kind::Part, p, track.phases.size());
        parts_[p].phases.push_back(phase);
        touchCarriers(p, parts_[p].phases.size() - 1);
    }

    void Timeline::attachPart(std::size_t p, double t, std::size_t r, const Eigen::Isometry3d &X_ee_part)
    {
        robot(r);
        PartPhase phase;
        phase.start = t;
        phase.mode = PartPhase::Mode::Carried;
        phase.robot = r;
        phase.X_ee_part = X_ee_part;
        appendPhase(p, phase);
    }

    void Timeline::placePart(std::size_t p, double t, const Eigen::Isometry3d &X_world_part)
    {
        PartPhase phase;
        phase.start = t;
        phase.mode = PartPhase::Mode::Resting;
        phase.X_world_part = X_world_part;
        appendPhase(p, phase);
    }

    Eigen::Isometry3d Timeline::releasePart(std::size_t p, double t)
    {
        const PartPhase &current = partPhaseAt(p, t);
        if (current.mode != PartPhase::Mode::Carried)
            throw std::logic_error("Timeline::releasePart: part '" + part(p).name +
                                   "' is not carried at t = " + num(t) + " s");
        const Eigen::Isometry3d X_world_part = partPoseAt(p, t);
        placePart(p, t, X_world_part);
        return X_world_part;
    }

    void Timeline::interpolate(const RobotTrack &track, double t, Eigen::VectorXd &q) const
    {
        const auto dof = static_cast<Eigen::Index>(track.dof);
        if (q.size() != dof)
            q.resize(dof);
        const std::vector<double> &times = track.times;
        // Eq. 2: before the first point and after T_r the robot holds the nearest end point.
        if (t <= times.front())
        {
            q = Eigen::Map<const Eigen::VectorXd>(track.positions.data(), dof);
            return;
        }
        if (t >= times.back())
        {
            q = Eigen::Map<const Eigen::VectorXd>(track.positions.data() + (times.size() - 1) * track.dof, dof);
            return;
        }
        const std::size_t hi =
            static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
        const std::size_t lo = hi - 1;
        const double s = (t - times[lo]) / (times[hi] - times[lo]);
        const Eigen::Map<const Eigen::VectorXd> a(track.positions.data() + lo * track.dof, dof);
        const Eigen::Map<const Eigen::VectorXd> b(track.positions.data() + hi * track.dof, dof);
        q = a + s * (b - a);
    }

    void Timeline::robotConfigurationAt(std::size_t r, double t, Eigen::VectorXd &q) const
    {
        interpolate(robot(r), t, q);
    }

    Eigen::VectorXd Timeline::robotConfigurationAt(std::size_t r, double t) const
    {
        Eigen::VectorXd q;
        interpolate(robot(r), t, q);
        return q;
    }

    const PartPhase &Timeline::partPhaseAt(std::size_t p, double t) const
    {
        const std::vector<PartPhase> &phases = part(p).phases;
        // The last phase whose start is <= t; phases[0] applies to all earlier times.
        const auto it = std::upper_bound(phases.begin() + 1, phases.end(), t,
                                         [](double time, const PartPhase &phase) { return time < phase.start; });
        return *(it - 1);
    }

    Eigen::Isometry3d Timeline::carriedPose(const PartPhase &phase, const Eigen::VectorXd &q) const
    {
        if (!X_world_ee_)
            throw std::logic_error("Timeline: a part is carried but no end-effector pose function was set");
        return X_world_ee_(phase.robot, q) * phase.X_ee_part;
    }

    Eigen::Isometry3d Timeline::partPoseAt(std::size_t p, double t) const
    {
        const PartPhase &phase = partPhaseAt(p, t);
        if (phase.mode == PartPhase::Mode::Resting)
            return phase.X_world_part;
        return carriedPose(phase, robotConfigurationAt(phase.robot, t));
    }

    void Timeline::stateAt(double t, SceneState &state) const
    {
        state.time = t;
        state.robotConfigurations.resize(robots_.size());
        for (std::size_t r = 0; r < robots_.size(); ++r)
            interpolate(robots_[r], t, state.robotConfigurations[r]);
        state.partPoses.resize(parts_.size());
        state.carrier.resize(parts_.size());
        for (std::size_t p = 0; p < parts_.size(); ++p)
        {
            const PartPhase &phase = partPhaseAt(p, t);
            if (phase.mode == PartPhase::Mode::Resting)
            {
                state.partPoses[p] = phase.X_world_part;
                state.carrier[p] = -1;
            }
            else
            {
                state.partPoses[p] = carriedPose(phase, state.robotConfigurations[phase.robot]);
                state.carrier[p] = static_cast<int>(phase.robot);
            }
        }
    }

    SceneState Timeline::stateAt(double t) const
    {
        SceneState state;
        stateAt(t, state);
        return state;
    }

    Trajectory Timeline::robotTrajectory(std::size_t r) const
    {
        const RobotTrack &track = robot(r);
        Trajectory out;
        out.times = track.times;
        out.positions.reserve(track.times.size());
        for (std::size_t i = 0; i < track.times.size(); ++i)
            out.positions.emplace_back(Eigen::Map<const Eigen::VectorXd>(track.positions.data() + i * track.dof,
                                                                         static_cast<Eigen::Index>(track.dof)));
        return out;
    }

    const std::vector<double> &Timeline::robotTimes(std::size_t r) const
    {
        return robot(r).times;
    }

    const std::vector<PartPhase> &Timeline::partPhases(std::size_t p) const
    {
        return part(p).phases;
    }

    TimelineCheckpoint Timeline::checkpoint() const
    {
        return {log_.size(), log_.empty() ? 0 : log_.back().serial};
    }

    void Timeline::rollback(const TimelineCheckpoint &checkpoint)
    {
        const std::uint64_t serialAtCheckpoint =
            checkpoint.logSize == 0 ? 0 : (checkpoint.logSize <= log_.size() ? log_[checkpoint.logSize - 1].serial : 0);
        if (checkpoint.logSize > log_.size() || serialAtCheckpoint != checkpoint.lastSerial)
            throw std::logic_error("Timeline::rollback: checkpoint is not on the current history");
        while (log_.size() > checkpoint.logSize)
        {
            const LogEntry &entry = log_.back();
            ++revision_;
            if (entry.kind == LogEntry::Kind::Robot)
            {
                RobotTrack &track = robots_[entry.index];
                track.times.resize(entry.previousSize);
                track.positions.resize(entry.previousSize * track.dof);
                track.revision = revision_;
            }
            else
            {
                touchCarriers(entry.index, entry.previousSize);
                parts_[entry.index].phases.resize(entry.previousSize);
            }
            log_.pop_back();
        }
    }
    void Timeline::assignMotion(const Timeline &other)
    {
        if (&other == this)
            return;
        if (other.robots_.size() != robots_.size() || other.parts_.size() != parts_.size())
            throw std::invalid_argument("Timeline::assignMotion: the timelines differ in their robots or parts");
        for (std::size_t r = 0; r < robots_.size(); ++r)
        {
            if (robots_[r].name != other.robots_[r].name)
                throw std::invalid_argument("Timeline::assignMotion: robot " + std::to_string(r) + " is '" +
                                            robots_[r].name + "' here, '" + other.robots_[r].name + "' there");
            if (robots_[r].revision != other.robots_[r].revision)
                robots_[r] = other.robots_[r];
        }
        for (std::size_t p = 0; p < parts_.size(); ++p)
            if (parts_[p].name != other.parts_[p].name)
                throw std::invalid_argument("Timeline::assignMotion: part " + std::to_string(p) + " is '" +
                                            parts_[p].name + "' here, '" + other.parts_[p].name + "' there");
        parts_ = other.parts_;
        log_ = other.log_;
        continuityTolerance_ = other.continuityTolerance_;
        nextSerial_ = other.nextSerial_;
        revision_ = other.revision_;
    }
}  // namespace stamp::scene
