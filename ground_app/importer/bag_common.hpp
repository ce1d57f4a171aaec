// Internal to tm_bag_import: the per-topic bookkeeping both readers share.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/core/robot_log.hpp"
#include "ground_app/importer/bag_reader.hpp"

namespace terramesh::importer::internal {

// Chooses the role of each topic from the options and the message types.
class TopicRoles {
 public:
  // topics: (name, type) of every topic in the bag.
  TopicRoles(const std::vector<std::pair<std::string, std::string>>& topics,
             const BagReadOptions& options);
  // "" when the topic is not imported.
  const std::string& RoleOf(const std::string& topic) const;
  // A role asked for whose topic the bag lacks, or whose type does not fit: the error to return.
  Status Check() const { return status_; }

 private:
  std::map<std::string, std::string> role_of_topic_;
  Status status_ = Status::Ok();
  std::string none_;
};

class TopicStats {
 public:
  LogTopic& For(const std::string& topic, const std::string& type, const std::string& role);
  // Counts one message with this header stamp.
  void Stamp(LogTopic& t, int64_t stamp_ns, const std::string& frame_id);
  std::vector<LogTopic> Take();

 private:
  std::map<std::string, LogTopic> topics_;
  std::map<std::string, std::set<std::string>> frames_;
  std::map<std::string, bool> has_last_;
};

}  // namespace terramesh::importer::internal
