// SPDX-License-Identifier: BSD-3-Clause
// RobotModel: URDF loading (urdfdom), validation with clear messages, planar expansion, sidecar.
#include <stamp/scene/Kinematics.h>
#include <stamp/scene/RobotModel.h>

#include <console_bridge/console.h>
#include <nlohmann/json.hpp>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace stamp::scene
{
    namespace fs = std::filesystem;

    namespace
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();

        std::string quoted(const std::string &kind, const std::string &name)
        {
            return kind + " '" + name + "'";
        }

        std::string formatNumber(double v)
        {
            std::ostringstream s;
            s << v;
            return s.str();
        }

        std::string readWholeFile(const std::string &path, const std::string &what)
        {
            std::error_code ec;
            if (!fs::exists(path, ec))
                throw ModelError(path, "", what + " not found");
            if (fs::is_directory(path, ec))
                throw ModelError(path, "", what + " is a directory, not a file");
            // A device or a pipe (/dev/zero, a FIFO) would be read forever.
            if (!fs::is_regular_file(path, ec))
                throw ModelError(path, "", what + " is not a regular file");
            std::ifstream in(path, std::ios::binary);
            if (!in)
                throw ModelError(path, "", "cannot open " + what + " for reading");
            std::ostringstream text;
            text << in.rdbuf();
            if (in.bad())
                throw ModelError(path, "", "error while reading " + what);
            return text.str();
        }

        // What the XML pre-pass learns about each <joint>: file order (for the q order) and line.
        struct JointXmlInfo
        {
            int order{0};
            int line{0};
        };

        struct XmlFacts
        {
            std::unordered_map<std::string, JointXmlInfo> joints;
            std::unordered_map<std::string, int> linkLines;
        };

        /** The joints must make a tree: each link the child of at most one joint, no loops.
            urdfdom rejects both with a log line only, and leaks the links of a loop (their
            shared pointers hold each other; found by fuzz/fuzz_robot_loader). */
        void checkTree(const TiXmlElement *robot, const std::string &source)
        {
            std::unordered_map<std::string, std::pair<std::string, int>>
                parentOf;                                          // child -> (parent link, joint line)
            std::unordered_map<std::string, std::string> jointOf;  // child -> joint name
            for (const TiXmlElement *j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint"))
            {
                const TiXmlElement *parent = j->FirstChildElement("parent");
                const TiXmlElement *child = j->FirstChildElement("child");
                const char *p = parent ? parent->Attribute("link") : nullptr;
                const char *c = child ? child->Attribute("link") : nullptr;
                if (p == nullptr || c == nullptr)
                    continue;  // urdfdom names the missing element
                const std::string name = j->Attribute("name") ? j->Attribute("name") : "";
                if (std::string(p) == c)
                    throw ModelError(source, quoted("joint", name), "joins link '" + std::string(c) + "' to itself",
                                     j->Row());
                auto [it, fresh] = parentOf.emplace(c, std::make_pair(std::string(p), j->Row()));
                if (!fresh)
                    throw ModelError(source, quoted("joint", name),
                                     "link '" + std::string(c) + "' is already the child of joint '" + jointOf[c] +
                                         "' (in a tree every link has one parent)",
                                     j->Row());
                jointOf[c] = name;
            }
            for (const auto &entry : parentOf)
            {
                // Walk up from each child; more steps than links means a loop.
                std::string link = entry.first;
                for (std::size_t steps = 0; parentOf.count(link) != 0; ++steps)
                {
                    if (steps > parentOf.size())
                        throw ModelError(
                            source, quoted("joint", jointOf[entry.first]),
                            "the joints form a loop through link '" + entry.first + "' (a robot is a tree of links)",
                            parentOf[entry.first].second);
                    link = parentOf[link].first;
                }
            }
        }

        // Check what urdfdom would reject with only a log line (or silently accept although we
        // cannot use it), so that the exception itself says what is wrong and where.
        XmlFacts validateXml(const std::string &xml, const std::string &source)
        {
            TiXmlDocument doc;
            doc.Parse(xml.c_str(), nullptr, TIXML_ENCODING_UTF8);
            if (doc.Error())
                throw ModelError(source, "", std::string("malformed XML: ") + doc.ErrorDesc(), doc.ErrorRow());
            const TiXmlElement *robot = doc.RootElement();
            if (robot == nullptr || std::string(robot->Value()) != "robot")
                throw ModelError(source, "", "the root element is not <robot>", robot ? robot->Row() : 0);

            XmlFacts facts;
            for (const TiXmlElement *l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link"))
            {
                const char *name = l->Attribute("name");
                if (name == nullptr)
                    throw ModelError(source, "<link>", "has no name attribute", l->Row());
                if (!facts.linkLines.emplace(name, l->Row()).second)
                    throw ModelError(source, quoted("link", name), "defined twice", l->Row());
            }

            int order = 0;
            for (const TiXmlElement *j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint"))
            {
                const int line = j->Row();
                const char *nameAttr = j->Attribute("name");
                if (nameAttr == nullptr)
                    throw ModelError(source, "<joint>", "has no name attribute", line);
                const std::string element = quoted("joint", nameAttr);
                if (!facts.joints.emplace(nameAttr, JointXmlInfo{order++, line}).second)
                    throw ModelError(source, element, "defined twice", line);

                const char *typeAttr = j->Attribute("type");
                if (typeAttr == nullptr)
                    throw ModelError(source, element, "has no type attribute", line);
                const std::string type = typeAttr;
                if (type == "floating")
                    throw ModelError(source, element,
                                     "floating joints are not supported (a free-flying body cannot be planned for; "
                                     "model a mobile base as a planar joint or as x / y / yaw joints)",
                                     line);
                if (type != "revolute" && type != "continuous" && type != "prismatic" && type != "fixed" &&
                    type != "planar")
                    throw ModelError(
                        source, element,
                        "unknown joint type '" + type + "' (expected revolute, continuous, prismatic, fixed or planar)",
                        line);
                if (j->FirstChildElement("mimic") != nullptr)
                    throw ModelError(source, element, "mimic joints are not supported (make the joint fixed)",
                                     j->FirstChildElement("mimic")->Row());
                if (type == "fixed")
                    continue;

                const bool bounded = type == "revolute" || type == "prismatic";
                const TiXmlElement *limit = j->FirstChildElement("limit");
                if (limit == nullptr)
                    throw ModelError(source, element,
                                     type + " joint has no <limit> (" +
                                         (bounded ? "lower, upper and velocity are" : "velocity is") + " required)",
                                     line);
                double velocity = 0.0;
                const int vres = limit->QueryDoubleAttribute("velocity", &velocity);
                if (vres == TIXML_NO_ATTRIBUTE)
                    throw ModelError(source, element,
                                     "<limit> has no velocity attribute (a velocity limit is required for every "
                                     "movable joint)",
                                     limit->Row());
                if (vres != TIXML_SUCCESS || !(velocity > 0.0) || !std::isfinite(velocity))
                    throw ModelError(source, element, "velocity limit must be a finite number > 0", limit->Row());
                double effort = 0.0;
                if (limit->QueryDoubleAttribute("effort", &effort) != TIXML_SUCCESS)
                    throw ModelError(source, element,
                                     "<limit> has no numeric effort attribute (URDF requires it; stamp ignores "
                                     "its value)",
                                     limit->Row());
                if (!bounded)
                    continue;
                double lower = 0.0, upper = 0.0;
                for (const char *attr : {"lower", "upper"})
                {
                    double &value = attr[0] == 'l' ? lower : upper;
                    const int res = limit->QueryDoubleAttribute(attr, &value);
                    if (res == TIXML_NO_ATTRIBUTE)
                        throw ModelError(source, element,
                                         "<limit> has no " + std::string(attr) +
                                             " attribute (position limits are "
                                             "required for " +
                                             type + " joints)",
                                         limit->Row());
                    if (res != TIXML_SUCCESS || !std::isfinite(value))
                        throw ModelError(source, element, "<limit> " + std::string(attr) + " is not a finite number",
                                         limit->Row());
                }
                if (!(lower < upper))
                    throw ModelError(source, element,
                                     "position limits must satisfy lower < upper (got " + formatNumber(lower) + ", " +
                                         formatNumber(upper) + "; use a fixed joint for a joint that cannot move)",
                                     limit->Row());
            }
            checkTree(robot, source);
            return facts;
        }

        // urdfdom reports problems through console_bridge only; collect them for our exception
        // (and keep them off stderr, our message says it all).
        class CapturingOutputHandler : public console_bridge::OutputHandler
        {
        public:
            void log(const std::string &text, console_bridge::LogLevel level, const char *, int) override
            {
                if (level < console_bridge::CONSOLE_BRIDGE_LOG_WARN)
                    return;
                if (!text_.empty())
                    text_ += "; ";
                text_ += text;
            }
            const std::string &text() const { return text_; }

        private:
            std::string text_;
        };

        urdf::ModelInterfaceSharedPtr parseWithUrdfdom(const std::string &xml, const std::string &source)
        {
            // console_bridge's handler is process-global; serialize our swaps of it.
            static std::mutex mutex;
            std::lock_guard<std::mutex> lock(mutex);
            CapturingOutputHandler capture;
            console_bridge::OutputHandler *previous = console_bridge::getOutputHandler();
            console_bridge::useOutputHandler(&capture);
            urdf::ModelInterfaceSharedPtr model;
            std::string exceptionText;
            try
            {
                model = urdf::parseURDF(xml);
            }
            catch (const std::exception &e)
            {
                exceptionText = e.what();
            }
            console_bridge::useOutputHandler(previous);
            if (!model)
            {
                std::string why = !exceptionText.empty() ? exceptionText : capture.text();
                if (why.empty())
                    why = "no details given";
                throw ModelError(source, "", "urdfdom rejected the robot description: " + why);
            }
            return model;
        }

        Eigen::Isometry3d toIsometry(const urdf::Pose &pose)
        {
            Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
            X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                             .normalized()
                             .toRotationMatrix();
            X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
            return X;
        }

        // Resolve a URDF mesh filename against the URDF's folder (see RobotModel.h).
        std::string resolveMeshPath(const std::string &filename, const std::string &baseDir, const std::string &source,
                                    const std::string &element)
        {
            const std::string packagePrefix = "package://";
            const std::string filePrefix = "file://";
            if (filename.compare(0, filePrefix.size(), filePrefix) == 0)
            {
                fs::path p = filename.substr(filePrefix.size());
                return (p.is_absolute() ? p : fs::path(baseDir) / p).lexically_normal().string();
            }
            if (filename.compare(0, packagePrefix.size(), packagePrefix) == 0)
            {
                const std::string rest = filename.substr(packagePrefix.size());
                const auto slash = rest.find('/');
                const std::string package = rest.substr(0, slash);
                const std::string inside = slash == std::string::npos ? "" : rest.substr(slash + 1);
                std::error_code ec;
                for (fs::path dir = fs::absolute(baseDir, ec); !dir.empty(); dir = dir.parent_path())
                {
                    if (dir.filename() == package)
                        return (dir / inside).string();
                    if (fs::is_directory(dir / package, ec))
                        return (dir / package / inside).string();
                    if (dir == dir.parent_path())
                        break;
                }
                throw ModelError(
                    source, element,
                    "cannot resolve mesh '" + filename + "': no folder '" + package + "' above the URDF's folder");
            }
            fs::path p = filename;
            return (p.is_absolute() ? p : fs::path(baseDir) / p).lexically_normal().string();
        }

        // A sphere around one shape, in the shape's frame (centre, radius).
        std::pair<Eigen::Vector3d, double> shapeBound(const Shape &shape, const TriangleMesh *mesh)
        {
            switch (shape.type)
            {
                case Shape::Type::Box:
                    return {Eigen::Vector3d::Zero(), 0.5 * shape.size.norm()};
                case Shape::Type::Cylinder:
                    return {Eigen::Vector3d::Zero(), std::hypot(shape.radius, 0.5 * shape.length)};
                case Shape::Type::Sphere:
                    return {Eigen::Vector3d::Zero(), shape.radius};
                case Shape::Type::Capsule:
                    return {Eigen::Vector3d::Zero(), 0.5 * shape.length + shape.radius};
                case Shape::Type::Mesh:
                {
                    if (mesh == nullptr || mesh->vertices.empty())
                        return {Eigen::Vector3d::Zero(), 0.0};
                    Eigen::AlignedBox3d box;
                    for (const auto &v : mesh->vertices)
                        box.extend(v);
                    const Eigen::Vector3d c = box.center();
                    double r = 0.0;
                    for (const auto &v : mesh->vertices)
                        r = std::max(r, (v - c).norm());
                    return {c, r};
                }
            }
            return {Eigen::Vector3d::Zero(), 0.0};
        }

        void computeLinkBound(Link &link)
        {
            if (link.collision.empty())
                return;
            std::vector<std::pair<Eigen::Vector3d, double>> spheres;
            Eigen::AlignedBox3d box;
            for (std::size_t i = 0; i < link.collision.size(); ++i)
            {
                auto [c, r] = shapeBound(link.collision[i].shape, link.meshes[i].get());
                const Eigen::Vector3d c_link = link.collision[i].X_parent_shape * c;
                spheres.emplace_back(c_link, r);
                box.extend(c_link - Eigen::Vector3d::Constant(r));
                box.extend(c_link + Eigen::Vector3d::Constant(r));
            }
            link.boundCenter = box.center();
            link.boundRadius = 0.0;
            for (const auto &[c, r] : spheres)
                link.boundRadius = std::max(link.boundRadius, (c - link.boundCenter).norm() + r);
        }

        const std::set<std::string> &knownCapabilities()
        {
            static const std::set<std::string> known{"pick", "place", "handover"};
            return known;
        }

        int lineOfByte(const std::string &text, std::size_t byte)
        {
            byte = std::min(byte, text.size());
            return 1 +
                   static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
        }
    }  // namespace

    ModelError::ModelError(std::string file, std::string element, std::string reason, int line)
      : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                           (element.empty() ? std::string() : element + ": ") + reason)
      , file_(std::move(file))
      , element_(std::move(element))
      , reason_(std::move(reason))
      , line_(line)
    {}

    const char *toString(JointType type)
    {
        switch (type)
        {
            case JointType::Revolute:
                return "revolute";
            case JointType::Continuous:
                return "continuous";
            case JointType::Prismatic:
                return "prismatic";
            case JointType::Fixed:
                return "fixed";
        }
        return "?";
    }

    const char *toString(EndEffectorType type)
    {
        return type == EndEffectorType::Vacuum ? "vacuum" : "two_finger";
    }

    bool endEffectorTypeFromString(const std::string &text, EndEffectorType &type)
    {
        if (text == "vacuum")
            type = EndEffectorType::Vacuum;
        else if (text == "two_finger")
            type = EndEffectorType::TwoFinger;
        else
            return false;
        return true;
    }

    /** Fills a RobotModel from urdfdom's tree and the sidecar. Friend of RobotModel. */
    class RobotModelBuilder
    {
    public:
        RobotModelBuilder(std::string source, std::string baseDir)
          : source_(std::move(source)), baseDir_(std::move(baseDir))
        {}

        std::shared_ptr<RobotModel> build(const std::string &xml)
        {
            facts_ = validateXml(xml, source_);
            const urdf::ModelInterfaceSharedPtr urdfModel = parseWithUrdfdom(xml, source_);
            model_ = std::make_shared<RobotModel>();
            model_->name_ = urdfModel->getName();
            model_->sourcePath_ = source_;
            const urdf::LinkConstSharedPtr root = urdfModel->getRoot();
            if (!root)
                throw ModelError(source_, "", "the robot has no root link");
            addLink(*root, -1);
            for (const auto &[name, link] : urdfModel->links_)
                if (model_->findLink(name) < 0)
                    throw ModelError(source_, quoted("link", name), "is not connected to the root link",
                                     lineOfLink(name));
            finishLimits();
            return model_;
        }

        void applySidecar(const std::string &path)
        {
            sidecar_ = path;
            text_ = readWholeFile(path, "sidecar file");
            nlohmann::json doc;
            try
            {
                doc = nlohmann::json::parse(text_, nullptr, true, /*ignore_comments=*/true);
            }
            catch (const nlohmann::json::parse_error &e)
            {
                throw ModelError(path, "", std::string("malformed JSON: ") + e.what(), lineOfByte(text_, e.byte));
            }
            catch (const nlohmann::json::exception &e)
            {
                // A number too large for a double (1e999) is out_of_range, not a parse error
                // (found by fuzz/fuzz_robot_loader).
                throw ModelError(path, "", std::string("malformed JSON: ") + e.what());
            }
            if (!doc.is_object())
                throw ModelError(path, "", "the top level must be a JSON object");
            for (const auto &[key, value] : doc.items())
            {
                (void)value;
                if (key != "format" && key != "home" && key != "end_effectors" && key != "capabilities" &&
                    key != "allowed_collisions")
                    throw ModelError(path, key,
                                     "unknown key (expected format, home, end_effectors, capabilities, "
                                     "allowed_collisions)");
            }
            if (doc.contains("format") && !(doc["format"].is_number_integer() && doc["format"].get<int>() == 1))
                throw ModelError(path, "format", "unsupported sidecar format (this version reads format 1)");
            if (doc.contains("home"))
                readHome(doc["home"]);
            if (doc.contains("end_effectors"))
                readEndEffectors(doc["end_effectors"]);
            if (doc.contains("capabilities"))
                readCapabilities(doc["capabilities"]);
            if (doc.contains("allowed_collisions"))
                readAllowed(doc["allowed_collisions"]);
            model_->sidecarPath_ = path;
        }

    private:
        int lineOfLink(const std::string &name) const
        {
            auto it = facts_.linkLines.find(name);
            return it == facts_.linkLines.end() ? 0 : it->second;
        }
        int lineOfJoint(const std::string &name) const
        {
            auto it = facts_.joints.find(name);
            return it == facts_.joints.end() ? 0 : it->second.line;
        }

        int newLink(const std::string &name, int parentJoint, int parentLink, int line)
        {
            if (model_->findLink(name) >= 0)
                throw ModelError(source_, quoted("link", name),
                                 "name used twice (links made for planar joints are called <joint>_x_link, "
                                 "<joint>_y_link)",
                                 line);
            Link link;
            link.name = name;
            link.line = line;
            link.parentJoint = parentJoint;
            link.parentLink = parentLink;
            model_->links_.push_back(std::move(link));
            const int index = static_cast<int>(model_->links_.size()) - 1;
            linkIndex_[name] = index;
            if (parentJoint >= 0)
                model_->joints_[static_cast<std::size_t>(parentJoint)].childLink = index;
            if (parentLink >= 0)
                model_->links_[static_cast<std::size_t>(parentLink)].childJoints.push_back(parentJoint);
            return index;
        }

        int newJoint(Joint joint)
        {
            if (jointIndex_.count(joint.name) != 0)
                throw ModelError(source_, quoted("joint", joint.urdfName),
                                 "joint name '" + joint.name +
                                     "' used twice (planar joints expand into "
                                     "<joint>_x, <joint>_y, <joint>_yaw)",
                                 lineOfJoint(joint.urdfName));
            if (joint.type != JointType::Fixed)
                joint.index = static_cast<int>(model_->activeJoints_.size());
            joint.line = lineOfJoint(joint.urdfName);
            model_->joints_.push_back(std::move(joint));
            const int index = static_cast<int>(model_->joints_.size()) - 1;
            jointIndex_[model_->joints_.back().name] = index;
            if (model_->joints_.back().index >= 0)
                model_->activeJoints_.push_back(index);
            return index;
        }

        // Depth-first: this link, then each child joint (in file order) and its subtree.
        void addLink(const urdf::Link &ulink, int parentJoint)
        {
            const int parentLink =
                parentJoint < 0 ? -1 : model_->joints_[static_cast<std::size_t>(parentJoint)].parentLink;
            const int index = newLink(ulink.name, parentJoint, parentLink, lineOfLink(ulink.name));
            readCollision(ulink, index);

            std::vector<urdf::JointSharedPtr> children = ulink.child_joints;
            std::sort(children.begin(), children.end(), [this](const auto &a, const auto &b) {
                return facts_.joints[a->name].order < facts_.joints[b->name].order;
            });
            for (const urdf::JointSharedPtr &ujoint : children)
            {
                const urdf::LinkConstSharedPtr child = findChild(ulink, ujoint->child_link_name);
                const int jointToChild = addJoint(*ujoint, index);
                addLink(*child, jointToChild);
            }
        }

        urdf::LinkConstSharedPtr findChild(const urdf::Link &parent, const std::string &name) const
        {
            for (const auto &c : parent.child_links)
                if (c->name == name)
                    return c;
            throw ModelError(source_, quoted("link", name), "child link not found", lineOfLink(name));
        }

        // Returns the index of the joint whose child is the URDF joint's child link (after planar expansion).
        int addJoint(const urdf::Joint &u, int parentLink)
        {
            const std::string element = quoted("joint", u.name);
            const int line = lineOfJoint(u.name);
            Joint j;
            j.name = u.name;
            j.urdfName = u.name;
            j.parentLink = parentLink;
            j.X_parent_joint = toIsometry(u.parent_to_joint_origin_transform);
            const Eigen::Vector3d axis(u.axis.x, u.axis.y, u.axis.z);
            if (u.type != urdf::Joint::FIXED)
            {
                if (!(axis.norm() > 1e-9) || !axis.allFinite())
                    throw ModelError(source_, element, "axis has zero length", line);
                j.axis = axis.normalized();
                j.maxVelocity = u.limits ? u.limits->velocity : 0.0;
            }
            switch (u.type)
            {
                case urdf::Joint::FIXED:
                    j.type = JointType::Fixed;
                    j.axis = Eigen::Vector3d::UnitZ();
                    return newJoint(std::move(j));
                case urdf::Joint::REVOLUTE:
                case urdf::Joint::PRISMATIC:
                    j.type = u.type == urdf::Joint::REVOLUTE ? JointType::Revolute : JointType::Prismatic;
                    j.lower = u.limits->lower;
                    j.upper = u.limits->upper;
                    return newJoint(std::move(j));
                case urdf::Joint::CONTINUOUS:
                    j.type = JointType::Continuous;
                    j.lower = -kInf;
                    j.upper = kInf;
                    return newJoint(std::move(j));
                case urdf::Joint::PLANAR:
                    return addPlanar(u, std::move(j), parentLink);
                default:
                    // validateXml() rejects floating/unknown types before urdfdom runs.
                    throw ModelError(source_, element, "unsupported joint type", line);
            }
        }

        // planar -> prismatic x, prismatic y, continuous yaw (about the plane normal).
        int addPlanar(const urdf::Joint &u, Joint base, int parentLink)
        {
            const Eigen::Vector3d n = base.axis;
            Eigen::Vector3d ux = Eigen::Vector3d::UnitX() - n.x() * n;
            if (ux.norm() < 1e-6)
                ux = Eigen::Vector3d::UnitY() - n.y() * n;
            ux.normalize();
            const Eigen::Vector3d uy = n.cross(ux);
            const bool bounded = u.limits && u.limits->lower < u.limits->upper;
            const int line = lineOfJoint(u.name);

            Joint jx = base;
            jx.name = u.name + "_x";
            jx.type = JointType::Prismatic;
            jx.axis = ux;
            jx.lower = bounded ? u.limits->lower : -kInf;
            jx.upper = bounded ? u.limits->upper : kInf;
            const int ix = newJoint(jx);
            const int lx = newLink(u.name + "_x_link", ix, parentLink, line);

            Joint jy = jx;
            jy.name = u.name + "_y";
            jy.parentLink = lx;
            jy.X_parent_joint = Eigen::Isometry3d::Identity();
            jy.axis = uy;
            const int iy = newJoint(jy);
            const int ly = newLink(u.name + "_y_link", iy, lx, line);

            Joint jyaw = jy;
            jyaw.name = u.name + "_yaw";
            jyaw.type = JointType::Continuous;
            jyaw.parentLink = ly;
            jyaw.axis = n;
            jyaw.lower = -kInf;
            jyaw.upper = kInf;
            return newJoint(jyaw);
        }

        void readCollision(const urdf::Link &ulink, int linkIndex)
        {
            Link &link = model_->links_[static_cast<std::size_t>(linkIndex)];
            const std::string element = quoted("link", ulink.name);
            for (const urdf::CollisionSharedPtr &c : ulink.collision_array)
            {
                if (!c || !c->geometry)
                    continue;
                PlacedShape placed;
                placed.X_parent_shape = toIsometry(c->origin);
                std::shared_ptr<const TriangleMesh> mesh;
                const urdf::Geometry &g = *c->geometry;
                switch (g.type)
                {
                    case urdf::Geometry::BOX:
                    {
                        const auto &b = static_cast<const urdf::Box &>(g);
                        placed.shape.type = Shape::Type::Box;
                        placed.shape.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
                        break;
                    }
                    case urdf::Geometry::CYLINDER:
                    {
                        const auto &cy = static_cast<const urdf::Cylinder &>(g);
                        placed.shape.type = Shape::Type::Cylinder;
                        placed.shape.radius = cy.radius;
                        placed.shape.length = cy.length;
                        break;
                    }
                    case urdf::Geometry::SPHERE:
                    {
                        placed.shape.type = Shape::Type::Sphere;
                        placed.shape.radius = static_cast<const urdf::Sphere &>(g).radius;
                        break;
                    }
                    case urdf::Geometry::MESH:
                    {
                        const auto &m = static_cast<const urdf::Mesh &>(g);
                        placed.shape.type = Shape::Type::Mesh;
                        placed.shape.scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
                        placed.shape.meshPath = resolveMeshPath(m.filename, baseDir_, source_, element);
                        mesh = loadMesh(placed.shape.meshPath, placed.shape.scale, element, lineOfLink(ulink.name));
                        break;
                    }
                    default:
                        throw ModelError(source_, element, "unsupported collision geometry", lineOfLink(ulink.name));
                }
                if (placed.shape.type != Shape::Type::Mesh)
                {
                    const bool ok = placed.shape.type == Shape::Type::Box
                                        ? (placed.shape.size.array() > 0.0).all()
                                        : placed.shape.radius > 0.0 &&
                                              (placed.shape.type == Shape::Type::Sphere || placed.shape.length > 0.0);
                    if (!ok)
                        throw ModelError(source_, element, "collision shape with a zero or negative size",
                                         lineOfLink(ulink.name));
                }
                link.collision.push_back(std::move(placed));
                link.meshes.push_back(std::move(mesh));
            }
            computeLinkBound(link);
        }

        std::shared_ptr<const TriangleMesh> loadMesh(const std::string &path, const Eigen::Vector3d &scale,
                                                     const std::string &element, int line)
        {
            std::ostringstream key;
            key << path << '|' << scale.x() << ',' << scale.y() << ',' << scale.z();
            auto it = meshCache_.find(key.str());
            if (it != meshCache_.end())
                return it->second;
            std::error_code ec;
            if (fs::exists(path, ec) && !fs::is_regular_file(path, ec))
                throw ModelError(source_, element, "collision mesh '" + path + "': not a regular file", line);
            try
            {
                auto mesh = loadTriangleMesh(path, scale);
                meshCache_[key.str()] = mesh;
                return mesh;
            }
            catch (const ModelError &e)
            {
                throw ModelError(source_, element, "collision mesh '" + path + "': " + e.reason(), line);
            }
        }

        void finishLimits()
        {
            const int n = model_->dof();
            model_->lower_.resize(n);
            model_->upper_.resize(n);
            model_->velocity_.resize(n);
            for (int k = 0; k < n; ++k)
            {
                const Joint &j =
                    model_->joints_[static_cast<std::size_t>(model_->activeJoints_[static_cast<std::size_t>(k)])];
                model_->lower_[k] = j.lower;
                model_->upper_[k] = j.upper;
                model_->velocity_[k] = j.maxVelocity;
            }
            model_->home_ = model_->clampToLimits(Eigen::VectorXd::Zero(n));
        }

        // ---- sidecar ----
        [[noreturn]] void sidecarError(const std::string &element, const std::string &reason) const
        {
            throw ModelError(sidecar_, element, reason);
        }

        double number(const nlohmann::json &v, const std::string &element) const
        {
            if (!v.is_number())
                sidecarError(element, "expected a number");
            const double d = v.get<double>();
            if (!std::isfinite(d))
                sidecarError(element, "expected a finite number");
            return d;
        }

        Eigen::Vector3d vector3(const nlohmann::json &v, const std::string &element) const
        {
            if (!v.is_array() || v.size() != 3)
                sidecarError(element, "expected an array of 3 numbers");
            return Eigen::Vector3d(number(v[0], element + "[0]"), number(v[1], element + "[1]"),
                                   number(v[2], element + "[2]"));
        }

        std::string string(const nlohmann::json &v, const std::string &element) const
        {
            if (!v.is_string())
                sidecarError(element, "expected a string");
            return v.get<std::string>();
        }

        int linkOf(const nlohmann::json &v, const std::string &element) const
        {
            const std::string name = string(v, element);
            const int index = model_->findLink(name);
            if (index < 0)
                sidecarError(element, "no link '" + name + "' in " + source_);
            return index;
        }

        void readHome(const nlohmann::json &home)
        {
            if (!home.is_object())
                sidecarError("home", "expected an object {joint name: position}");
            Eigen::VectorXd q = model_->home_;
            std::vector<bool> given(static_cast<std::size_t>(model_->dof()), false);
            for (const auto &[name, value] : home.items())
            {
                const std::string element = "home." + name;
                const int k = model_->variableIndex(name);
                if (k < 0)
                    sidecarError(element, "no active joint of that name in " + source_);
                q[k] = number(value, element);
                given[static_cast<std::size_t>(k)] = true;
                if (q[k] < model_->lower_[k] || q[k] > model_->upper_[k])
                    sidecarError(element, "position " + formatNumber(q[k]) + " outside the joint limits [" +
                                              formatNumber(model_->lower_[k]) + ", " + formatNumber(model_->upper_[k]) +
                                              "]");
            }
            for (int k = 0; k < model_->dof(); ++k)
                if (!given[static_cast<std::size_t>(k)])
                    sidecarError("home", "joint '" + model_->variableNames()[static_cast<std::size_t>(k)] +
                                             "' missing (give every active joint)");
            model_->home_ = q;
        }

        void readEndEffectors(const nlohmann::json &list)
        {
            if (!list.is_array())
                sidecarError("end_effectors", "expected an array");
            for (std::size_t i = 0; i < list.size(); ++i)
            {
                const std::string at = "end_effectors[" + std::to_string(i) + "]";
                const nlohmann::json &e = list[i];
                if (!e.is_object())
                    sidecarError(at, "expected an object");
                for (const auto &[key, value] : e.items())
                {
                    (void)value;
                    if (key != "name" && key != "type" && key != "link" && key != "xyz" && key != "rpy" &&
                        key != "max_opening" && key != "min_opening")
                        sidecarError(at + "." + key,
                                     "unknown key (expected name, type, link, xyz, rpy, max_opening, min_opening)");
                }
                for (const char *required : {"name", "type", "link"})
                    if (!e.contains(required))
                        sidecarError(at + "." + required, "missing");
                EndEffector ee;
                ee.name = string(e["name"], at + ".name");
                if (ee.name.empty())
                    sidecarError(at + ".name", "must not be empty");
                if (model_->findEndEffector(ee.name) != nullptr)
                    sidecarError(at + ".name", "end effector '" + ee.name + "' declared twice");
                const std::string type = string(e["type"], at + ".type");
                if (!endEffectorTypeFromString(type, ee.type))
                    sidecarError(at + ".type", "unknown type '" + type + "' (expected vacuum or two_finger)");
                ee.link = linkOf(e["link"], at + ".link");
                ee.linkName = model_->links_[static_cast<std::size_t>(ee.link)].name;
                const Eigen::Vector3d xyz =
                    e.contains("xyz") ? vector3(e["xyz"], at + ".xyz") : Eigen::Vector3d::Zero();
                const Eigen::Vector3d rpy =
                    e.contains("rpy") ? vector3(e["rpy"], at + ".rpy") : Eigen::Vector3d::Zero();
                ee.X_link_tool = poseFromXyzRpy(xyz, rpy);
                if (ee.type == EndEffectorType::TwoFinger)
                {
                    if (!e.contains("max_opening"))
                        sidecarError(at + ".max_opening", "missing (required for two_finger)");
                    ee.maxOpening = number(e["max_opening"], at + ".max_opening");
                    ee.minOpening = e.contains("min_opening") ? number(e["min_opening"], at + ".min_opening") : 0.0;
                    if (!(ee.maxOpening > 0.0))
                        sidecarError(at + ".max_opening", "must be > 0");
                    if (ee.minOpening < 0.0 || ee.minOpening > ee.maxOpening)
                        sidecarError(at + ".min_opening", "must be within [0, max_opening]");
                }
                else if (e.contains("max_opening") || e.contains("min_opening"))
                    sidecarError(at, "max_opening / min_opening only apply to two_finger end effectors");
                model_->endEffectors_.push_back(std::move(ee));
            }
        }

        void readCapabilities(const nlohmann::json &list)
        {
            if (!list.is_array())
                sidecarError("capabilities", "expected an array of strings");
            for (std::size_t i = 0; i < list.size(); ++i)
            {
                const std::string at = "capabilities[" + std::to_string(i) + "]";
                const std::string c = string(list[i], at);
                if (knownCapabilities().count(c) == 0)
                    sidecarError(at, "unknown capability '" + c + "' (known: pick, place, handover)");
                if (model_->hasCapability(c))
                    sidecarError(at, "capability '" + c + "' listed twice");
                model_->capabilities_.push_back(c);
            }
        }

        void readAllowed(const nlohmann::json &list)
        {
            if (!list.is_array())
                sidecarError("allowed_collisions", "expected an array of [link, link] pairs");
            for (std::size_t i = 0; i < list.size(); ++i)
            {
                const std::string at = "allowed_collisions[" + std::to_string(i) + "]";
                if (!list[i].is_array() || list[i].size() != 2)
                    sidecarError(at, "expected a pair [link, link]");
                const int a = linkOf(list[i][0], at + "[0]");
                const int b = linkOf(list[i][1], at + "[1]");
                if (a == b)
                    sidecarError(at, "a link cannot be paired with itself");
                model_->allowedCollisions_.emplace_back(a, b);
            }
            std::sort(model_->allowedCollisions_.begin(), model_->allowedCollisions_.end());
            model_->allowedCollisions_.erase(
                std::unique(model_->allowedCollisions_.begin(), model_->allowedCollisions_.end()),
                model_->allowedCollisions_.end());
        }

        std::string source_;
        std::string baseDir_;
        std::string sidecar_;
        std::string text_;
        XmlFacts facts_;
        std::shared_ptr<RobotModel> model_;
        std::unordered_map<std::string, int> linkIndex_;
        std::unordered_map<std::string, int> jointIndex_;
        std::map<std::string, std::shared_ptr<const TriangleMesh>> meshCache_;

        friend class RobotModel;
    };

    namespace
    {
        std::shared_ptr<const RobotModel> finish(std::shared_ptr<RobotModel> model, const LoadOptions &options)
        {
            model->recomputeSelfCollisionPairs(options.selfCollision);
            return model;
        }
    }  // namespace

    std::shared_ptr<const RobotModel> RobotModel::loadFile(const std::string &urdfPath, const LoadOptions &options)
    {
        const std::string xml = readWholeFile(urdfPath, "URDF file");
        const fs::path path(urdfPath);
        std::string baseDir = path.parent_path().string();
        if (baseDir.empty())
            baseDir = ".";
        RobotModelBuilder builder(urdfPath, baseDir);
        std::shared_ptr<RobotModel> model = builder.build(xml);

        std::string sidecar = options.sidecarPath;
        if (sidecar.empty())
        {
            const fs::path candidate = path.parent_path() / (path.stem().string() + ".robot.json");
            std::error_code ec;
            if (fs::exists(candidate, ec))
                sidecar = candidate.string();
            else if (options.requireSidecar)
                throw ModelError(urdfPath, "", "no sidecar file '" + candidate.string() + "' beside the URDF");
        }
        if (!sidecar.empty())
            builder.applySidecar(sidecar);
        return finish(std::move(model), options);
    }

    std::shared_ptr<const RobotModel> RobotModel::loadString(const std::string &urdfXml, const std::string &sourceName,
                                                             const LoadOptions &options, const std::string &baseDir)
    {
        RobotModelBuilder builder(sourceName, baseDir.empty() ? std::string(".") : baseDir);
        std::shared_ptr<RobotModel> model = builder.build(urdfXml);
        if (!options.sidecarPath.empty())
        {
            const fs::path p(options.sidecarPath);
            builder.applySidecar(p.is_absolute() ? p.string() : (fs::path(baseDir) / p).string());
        }
        else if (options.requireSidecar)
            throw ModelError(sourceName, "", "a sidecar file is required but none was given");
        return finish(std::move(model), options);
    }

    int RobotModel::findLink(const std::string &name) const
    {
        for (std::size_t i = 0; i < links_.size(); ++i)
            if (links_[i].name == name)
                return static_cast<int>(i);
        return -1;
    }

    int RobotModel::findJoint(const std::string &name) const
    {
        for (std::size_t i = 0; i < joints_.size(); ++i)
            if (joints_[i].name == name)
                return static_cast<int>(i);
        return -1;
    }

    int RobotModel::linkIndex(const std::string &name) const
    {
        const int i = findLink(name);
        if (i < 0)
            throw std::out_of_range("robot '" + name_ + "' has no link '" + name + "'");
        return i;
    }

    int RobotModel::jointIndex(const std::string &name) const
    {
        const int i = findJoint(name);
        if (i < 0)
            throw std::out_of_range("robot '" + name_ + "' has no joint '" + name + "'");
        return i;
    }

    bool RobotModel::isAncestor(int ancestor, int link) const
    {
        for (int l = link; l >= 0; l = links_[static_cast<std::size_t>(l)].parentLink)
            if (l == ancestor)
                return true;
        return false;
    }

    std::vector<std::string> RobotModel::variableNames() const
    {
        std::vector<std::string> names;
        names.reserve(activeJoints_.size());
        for (int j : activeJoints_)
            names.push_back(joints_[static_cast<std::size_t>(j)].name);
        return names;
    }

    int RobotModel::variableIndex(const std::string &jointName) const
    {
        const int j = findJoint(jointName);
        return j < 0 ? -1 : joints_[static_cast<std::size_t>(j)].index;
    }

    bool RobotModel::withinLimits(const Eigen::Ref<const Eigen::VectorXd> &q, double tolerance) const
    {
        if (q.size() != dof())
            return false;
        return ((q.array() >= lower_.array() - tolerance) && (q.array() <= upper_.array() + tolerance)).all();
    }

    Eigen::VectorXd RobotModel::clampToLimits(const Eigen::Ref<const Eigen::VectorXd> &q) const
    {
        if (q.size() != dof())
            throw std::invalid_argument("RobotModel::clampToLimits: q has " + std::to_string(q.size()) +
                                        " entries, robot '" + name_ + "' has " + std::to_string(dof()) + " joints");
        return q.cwiseMax(lower_).cwiseMin(upper_);
    }

    const EndEffector *RobotModel::findEndEffector(const std::string &name) const
    {
        for (const EndEffector &ee : endEffectors_)
            if (ee.name == name)
                return &ee;
        return nullptr;
    }

    const EndEffector &RobotModel::endEffector(const std::string &name) const
    {
        const EndEffector *ee = findEndEffector(name);
        if (ee == nullptr)
            throw std::out_of_range("robot '" + name_ + "' has no end effector '" + name + "'");
        return *ee;
    }

    bool RobotModel::hasCapability(const std::string &capability) const
    {
        return std::find(capabilities_.begin(), capabilities_.end(), capability) != capabilities_.end();
    }

    void RobotModel::setPositionLimits(const std::string &jointName, double lower, double upper)
    {
        const int k = variableIndex(jointName);
        if (k < 0)
            throw std::invalid_argument("robot '" + name_ + "' has no active joint '" + jointName + "'");
        if (!(lower <= upper))
            throw std::invalid_argument("setPositionLimits('" + jointName + "'): lower > upper");
        Joint &j = joints_[static_cast<std::size_t>(activeJoints_[static_cast<std::size_t>(k)])];
        j.lower = lower_[k] = lower;
        j.upper = upper_[k] = upper;
        home_[k] = std::min(std::max(home_[k], lower), upper);
    }

    void RobotModel::setHome(const Eigen::Ref<const Eigen::VectorXd> &q)
    {
        if (!withinLimits(q))
            throw std::invalid_argument("RobotModel::setHome: configuration of robot '" + name_ +
                                        "' has the wrong size or is outside the joint limits");
        home_ = q;
    }

    void RobotModel::recomputeSelfCollisionPairs(const SelfCollisionOptions &options)
    {
        selfCollision_ = computeSelfCollisionPairs(*this, options);
    }
}  // namespace stamp::scene
