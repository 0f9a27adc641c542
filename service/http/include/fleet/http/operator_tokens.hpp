#pragma once
// Who may send goals and tasks from the web view: one token per operator, so that
// one operator's token can be revoked without the others' or a restart
// (docs/operations.md, "Operators and their tokens").
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace fleet::http {

/// One operator's line of a tokens file.
struct OperatorToken {
  std::string name;   ///< 1-64 characters of A-Z a-z 0-9 _ . - @
  std::string token;  ///< 16-256 printable ASCII characters, no blanks
};

/// The lines of a tokens file: "NAME TOKEN" per operator; blank lines and lines
/// starting with '#' are skipped. Throws std::invalid_argument naming `source`, the
/// line and what is wrong (a bad name or token, a name or a token given twice).
std::vector<OperatorToken> parse_operator_tokens(const std::string& text, const std::string& source);

/// Why a request was refused, for the log and the counts.
enum class Refusal : std::uint8_t { None, NoToken, WrongToken, RevokedToken, TokensFileUnusable };
constexpr int kRefusalKinds = 5;
/// "no_token", "wrong_token", ...: the label of /metrics' fleet_web_refused_total.
const char* refusal_label(Refusal r);

class OperatorTokens {
 public:
  struct Verdict {
    Refusal refusal = Refusal::None;
    std::string operator_name;  ///< who, when accepted (or whose revoked token it was)
    std::string reason;         ///< for the client, when refused
    bool ok() const { return refusal == Refusal::None; }
  };

  /// One token for the server's life, as --http-token-file and the random token give.
  static std::unique_ptr<OperatorTokens> fixed(std::string name, std::string token);
  /// The operators of the file at `path`, read again at every check so that a line
  /// deleted is refused from the next request on. Throws std::runtime_error naming the
  /// file when it cannot be read or is malformed now. Later, a file that cannot be read
  /// or is malformed refuses every token until it is fixed (fail closed).
  static std::unique_ptr<OperatorTokens> from_file(std::string path);

  /// The verdict on the bearer token a request presented (empty: none). Compares in
  /// time that does not depend on where a wrong token differs. Thread-safe.
  Verdict check(const std::string& presented);

  /// Operators allowed now (the file as last read).
  std::size_t operators() const;
  /// A line for the log when the file changed since the last call (operators added or
  /// revoked, or why it is unusable); empty otherwise.
  std::string take_change();

 private:
  OperatorTokens() = default;
  void reload();  // with m_ held

  std::string path_;  ///< empty: fixed
  mutable std::mutex m_;
  std::string text_;  ///< the file's text as last read
  std::vector<OperatorToken> current_;
  std::vector<OperatorToken> revoked_;  ///< tokens of earlier reads that are no longer there
  std::string unusable_;                ///< why the file is unusable now; empty: it is fine
  std::string change_;
};

}  // namespace fleet::http
