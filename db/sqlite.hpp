// A thin RAII layer over the SQLite C API (STYLE.md: SQLiteCpp / SQLite itself): a connection, a
// prepared statement, and a transaction that rolls back unless committed. Errors come back as
// Status/Result naming the SQL and SQLite's message; nothing throws.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/error.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace terramesh::db {

class Statement;

class Database {
 public:
  // flags: SQLite's SQLITE_OPEN_* flags. `name` is what path() reports and error messages say
  // (default: path; set it when path is a file: URI).
  static Result<Database> Open(const std::string& path, int flags, const std::string& name = "");

  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  // Runs one or more statements that return no rows of interest.
  Status Exec(std::string_view sql);
  Result<Statement> Prepare(std::string_view sql);
  // A single integer from a query such as "PRAGMA user_version" or "SELECT COUNT(*) ...".
  Result<int64_t> QueryInt(std::string_view sql);
  // The first column of every row, as text.
  Result<std::vector<std::string>> QueryTexts(std::string_view sql);

  int64_t LastInsertRowId() const;
  // Rows changed by the last INSERT / UPDATE / DELETE.
  int64_t Changes() const;
  std::string ErrorMessage() const;
  sqlite3* handle() { return db_; }
  const std::string& path() const { return path_; }

 private:
  Database(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  sqlite3* db_ = nullptr;
  std::string path_;
};

// SQLite's storage classes (SQLITE_INTEGER ... SQLITE_NULL).
inline constexpr int kColumnInteger = 1;
inline constexpr int kColumnFloat = 2;
inline constexpr int kColumnText = 3;
inline constexpr int kColumnBlob = 4;
inline constexpr int kColumnNull = 5;

class Statement {
 public:
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Parameters are 1-based, as in SQLite. Blobs and text are copied (SQLITE_TRANSIENT).
  Status BindInt64(int index, int64_t value);
  Status BindDouble(int index, double value);
  Status BindText(int index, std::string_view value);
  Status BindBlob(int index, std::span<const unsigned char> bytes);
  Status BindNull(int index);

  // True when a row is available, false when the statement is done.
  Result<bool> Step();
  Status Reset();

  // Columns are 0-based.
  int ColumnCount() const;
  int ColumnType(
      int column) const;  // kColumnInteger, kColumnFloat, kColumnText, kColumnBlob, kColumnNull
  bool ColumnIsNull(int column) const;
  int64_t ColumnInt64(int column) const;
  double ColumnDouble(int column) const;
  std::string ColumnText(int column) const;
  std::span<const unsigned char> ColumnBlob(int column) const;  // valid until the next Step

 private:
  friend class Database;
  Statement(sqlite3_stmt* stmt, sqlite3* db) : stmt_(stmt), db_(db) {}
  Status Check(int rc, const char* what) const;
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
};

// BEGIN IMMEDIATE on construction; ROLLBACK on destruction unless Commit() succeeded.
class Transaction {
 public:
  static Result<Transaction> Begin(Database& db);
  Transaction(Transaction&& other) noexcept;
  Transaction& operator=(Transaction&&) = delete;
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();

  Status Commit();
  bool committed() const { return done_; }

 private:
  explicit Transaction(Database* db) : db_(db) {}
  Database* db_ = nullptr;
  bool done_ = false;
};

}  // namespace terramesh::db
