# The SQLite archive (docs/archive.md). Knows core types only: no proto, no gRPC.
tm_add_library(tm_db
  SOURCES sqlite.cpp archive.cpp archive_records.cpp imported_log.cpp
  DEPS tm_core SQLite::SQLite3)
