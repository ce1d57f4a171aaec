#include "db/sqlite.hpp"

#include <sqlite3.h>

#include <utility>

namespace terramesh::db {
namespace {

// SQLITE_NOTADB / SQLITE_CORRUPT mean the stored bytes are not what they should be.
ErrorCode CodeOf(int rc) {
  switch (rc & 0xff) {
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
      return ErrorCode::kDataLoss;
    case SQLITE_CANTOPEN:
      return ErrorCode::kNotFound;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return ErrorCode::kUnavailable;
    case SQLITE_READONLY:
    case SQLITE_CONSTRAINT:
      return ErrorCode::kFailedPrecondition;
    case SQLITE_FULL:
    case SQLITE_IOERR:
      return ErrorCode::kUnavailable;
    default:
      return ErrorCode::kInternal;
  }
}

// What an operator can do about the common environmental failures.
std::string_view Hint(int rc) {
  switch (rc & 0xff) {
    case SQLITE_FULL:
      return " (the disk is full or the archive reached its size limit; nothing of this write "
             "was stored)";
    case SQLITE_IOERR:
      return " (the operating system refused a read or write; nothing of this write was stored)";
    case SQLITE_READONLY:
      return " (the archive file or its folder is not writable)";
    default:
      return "";
  }
}

Error SqlError(sqlite3* db, int rc, std::string_view what) {
  std::string message(what);
  message += ": ";
  message += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  message += Hint(rc);
  return Error{CodeOf(rc), std::move(message)};
}

std::string Abbreviate(std::string_view sql) {
  std::string s(sql.substr(0, 60));
  for (char& c : s) {
    if (c == '\n') c = ' ';
  }
  return sql.size() > 60 ? s + "..." : s;
}

}  // namespace

Result<Database> Database::Open(const std::string& path, int flags, const std::string& name) {
  sqlite3* db = nullptr;
  const std::string shown = name.empty() ? path : name;
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    Error e = SqlError(db, rc, "cannot open " + shown);
    sqlite3_close(db);
    return e;
  }
  sqlite3_extended_result_codes(db, 1);
  return Database(db, shown);
}

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), path_(std::move(other.path_)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    if (db_ != nullptr) sqlite3_close_v2(db_);
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
  }
  return *this;
}

Database::~Database() {
  if (db_ != nullptr) sqlite3_close_v2(db_);
}

Status Database::Exec(std::string_view sql) {
  const std::string text(sql);
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string message = "SQL '" + Abbreviate(sql) + "': " + (err != nullptr ? err : "error");
    message += Hint(rc);
    sqlite3_free(err);
    return Error{CodeOf(rc), std::move(message)};
  }
  return Status::Ok();
}

Result<Statement> Database::Prepare(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(stmt);
    return SqlError(db_, rc, "SQL '" + Abbreviate(sql) + "'");
  }
  return Statement(stmt, db_);
}

Result<int64_t> Database::QueryInt(std::string_view sql) {
  auto stmt = Prepare(sql);
  if (!stmt.ok()) return stmt.error();
  auto row = stmt->Step();
  if (!row.ok()) return row.error();
  if (!*row) return NotFound("SQL '" + Abbreviate(sql) + "': no row");
  return stmt->ColumnInt64(0);
}

Result<std::vector<std::string>> Database::QueryTexts(std::string_view sql) {
  auto stmt = Prepare(sql);
  if (!stmt.ok()) return stmt.error();
  std::vector<std::string> out;
  for (;;) {
    auto row = stmt->Step();
    if (!row.ok()) return row.error();
    if (!*row) break;
    out.push_back(stmt->ColumnText(0));
  }
  return out;
}

int64_t Database::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }

int64_t Database::Changes() const { return sqlite3_changes64(db_); }

std::string Database::ErrorMessage() const { return sqlite3_errmsg(db_); }

Statement::Statement(Statement&& other) noexcept
    : stmt_(std::exchange(other.stmt_, nullptr)), db_(other.db_) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    stmt_ = std::exchange(other.stmt_, nullptr);
    db_ = other.db_;
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Status Statement::Check(int rc, const char* what) const {
  if (rc == SQLITE_OK) return Status::Ok();
  return SqlError(db_, rc, std::string(what) + " in '" + Abbreviate(sqlite3_sql(stmt_)) + "'");
}

Status Statement::BindInt64(int index, int64_t value) {
  return Check(sqlite3_bind_int64(stmt_, index, value), "bind");
}
Status Statement::BindDouble(int index, double value) {
  return Check(sqlite3_bind_double(stmt_, index, value), "bind");
}
Status Statement::BindText(int index, std::string_view value) {
  return Check(
      sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
      "bind");
}
Status Statement::BindBlob(int index, std::span<const unsigned char> bytes) {
  // A zero-length blob is still a blob (not NULL): bind_zeroblob keeps that distinction.
  if (bytes.empty()) return Check(sqlite3_bind_zeroblob(stmt_, index, 0), "bind");
  return Check(sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT),
               "bind");
}
Status Statement::BindNull(int index) { return Check(sqlite3_bind_null(stmt_, index), "bind"); }

Result<bool> Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return SqlError(db_, rc, "step '" + Abbreviate(sqlite3_sql(stmt_)) + "'");
}

Status Statement::Reset() {
  sqlite3_reset(stmt_);
  return Check(sqlite3_clear_bindings(stmt_), "clear bindings");
}

int Statement::ColumnCount() const { return sqlite3_column_count(stmt_); }

int Statement::ColumnType(int column) const { return sqlite3_column_type(stmt_, column); }

bool Statement::ColumnIsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}
int64_t Statement::ColumnInt64(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::ColumnDouble(int column) const { return sqlite3_column_double(stmt_, column); }
std::string Statement::ColumnText(int column) const {
  const auto* text = sqlite3_column_text(stmt_, column);
  if (text == nullptr) return {};
  return {reinterpret_cast<const char*>(text),
          static_cast<size_t>(sqlite3_column_bytes(stmt_, column))};
}
std::span<const unsigned char> Statement::ColumnBlob(int column) const {
  const auto* data = static_cast<const unsigned char*>(sqlite3_column_blob(stmt_, column));
  const int n = sqlite3_column_bytes(stmt_, column);
  if (data == nullptr || n <= 0) return {};
  return {data, static_cast<size_t>(n)};
}

Result<Transaction> Transaction::Begin(Database& db) {
  TM_RETURN_IF_ERROR(db.Exec("BEGIN IMMEDIATE"));
  return Transaction(&db);
}

Transaction::Transaction(Transaction&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), done_(other.done_) {}

Transaction::~Transaction() {
  if (db_ != nullptr && !done_) {
    // The rollback's status has no one to go to: a failed ROLLBACK leaves SQLite to roll the
    // journal back when the connection closes.
    (void)db_->Exec("ROLLBACK");
  }
}

Status Transaction::Commit() {
  TM_CHECK(db_ != nullptr && !done_) << "Commit() on a finished transaction";
  TM_RETURN_IF_ERROR(db_->Exec("COMMIT"));
  done_ = true;
  return Status::Ok();
}

}  // namespace terramesh::db
