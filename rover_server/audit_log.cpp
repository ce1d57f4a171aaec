#include "rover_server/audit_log.hpp"

#include <algorithm>

#include "common/core/check.hpp"

namespace terramesh::rover {

AuditLog::AuditLog(size_t capacity) : capacity_(capacity) { TM_CHECK(capacity > 0) << capacity; }

int64_t AuditLog::Append(AuditRecord record) {
  std::lock_guard lock(mutex_);
  record.sequence = next_++;
  records_.push_back(std::move(record));
  while (records_.size() > capacity_) records_.pop_front();
  return records_.back().sequence;
}

AuditPage AuditLog::After(int64_t after, size_t max) const {
  std::lock_guard lock(mutex_);
  AuditPage page;
  page.last = next_ - 1;
  if (records_.empty()) return page;
  page.first_kept = records_.front().sequence;
  // Sequences are contiguous: the first record after `after` is at a known offset.
  const int64_t start = std::max<int64_t>(after + 1, page.first_kept);
  for (int64_t s = start; s <= page.last && page.records.size() < max; ++s) {
    page.records.push_back(records_[static_cast<size_t>(s - page.first_kept)]);
  }
  return page;
}

}  // namespace terramesh::rover
