#pragma once
/// @file dbc.hpp
/// The DBC database model and its parser (Vector CANdb++ text format).
///
/// Understood statements: VERSION, BU_, BO_, SG_ (plain, multiplexor `M`,
/// multiplexed `m<n>`, and `m<n>M`), VAL_TABLE_, VAL_ (signal value tables),
/// CM_ (database, node, message and signal comments), SIG_VALTYPE_ (IEEE
/// float / double signals). Every other statement (NS_, BS_, BA_DEF_, BA_,
/// BO_TX_BU_, SG_MUL_VAL_, EV_, ...) is skipped to its line end (or the
/// end of a string that spans lines). A BO_ id with bit 31 set is an extended (29-bit) id.

#include <cstdint>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "cooptraj/common/error.hpp"

namespace cooptraj::can {

/// A DBC file is malformed; the message is "<source>:<line>: <what>".
class DbcError : public Error {
 public:
  explicit DbcError(const std::string& what) : Error(what) {}
};

/// Bit layout of a signal.
enum class ByteOrder : std::uint8_t {
  kIntel = 1,     ///< little endian (`@1`); start bit = LSB
  kMotorola = 0,  ///< big endian (`@0`); start bit = MSB in DBC's sawtooth numbering
};

/// How a signal's raw bits are interpreted.
enum class ValueType : std::uint8_t {
  kInteger = 0,  ///< unsigned or two's-complement integer (the default)
  kFloat32 = 1,  ///< IEEE 754 single (SIG_VALTYPE_ 1), length 32
  kFloat64 = 2,  ///< IEEE 754 double (SIG_VALTYPE_ 2), length 64
};

/// Role of a signal in simple multiplexing.
enum class MuxRole : std::uint8_t {
  kNone = 0,         ///< always present
  kMultiplexor = 1,  ///< `M`: selects which multiplexed signals are present
  kMultiplexed = 2,  ///< `m<n>`: present when the multiplexor's raw value is n
};

/// One signal of a message.
struct DbcSignal {
  std::string name;
  std::uint32_t start_bit = 0;  ///< DBC start bit (Intel: LSB; Motorola: MSB, sawtooth numbering)
  std::uint32_t length = 0;     ///< [bits], 1..64
  ByteOrder byte_order = ByteOrder::kIntel;
  bool is_signed = false;  ///< `-`: two's complement
  ValueType value_type = ValueType::kInteger;
  double scale = 1.0;  ///< physical = raw * scale + offset
  double offset = 0.0;
  double minimum = 0.0;  ///< [unit]; minimum == maximum == 0 means "not given"
  double maximum = 0.0;  ///< [unit]
  std::string unit;      ///< e.g. "km/h", "rad/s", "deg"
  std::vector<std::string> receivers;
  MuxRole mux_role = MuxRole::kNone;
  std::uint64_t mux_value = 0;                      ///< for kMultiplexed: the multiplexor value selecting it
  bool is_also_multiplexor = false;                 ///< `m<n>M` (extended multiplexing): also a multiplexor
  std::map<std::int64_t, std::string> value_table;  ///< raw value -> label (VAL_)
  std::string comment;                              ///< CM_ SG_
  std::uint32_t line = 0;                           ///< 1-based line of the SG_ statement

  /// Whether min/max were given (not both 0).
  [[nodiscard]] bool has_range() const noexcept { return minimum != 0.0 || maximum != 0.0; }
};

/// One message (frame layout).
struct DbcMessage {
  std::uint32_t id = 0;   ///< CAN id without the extended flag
  bool extended = false;  ///< 29-bit id (BO_ id had bit 31 set)
  std::string name;
  std::uint32_t dlc = 0;  ///< [bytes]
  std::string transmitter;
  std::vector<DbcSignal> signals;
  std::string comment;     ///< CM_ BO_
  std::uint32_t line = 0;  ///< 1-based line of the BO_ statement
  /// VECTOR__INDEPENDENT_SIG_MSG (id 0xC0000000): a container for signals not
  /// sent in any frame; never matched against the bus.
  bool pseudo = false;

  /// The signal called `name`, or nullptr.
  [[nodiscard]] const DbcSignal* find_signal(std::string_view signal_name) const noexcept;
  /// The multiplexor signal, or nullptr when the message is not multiplexed.
  [[nodiscard]] const DbcSignal* multiplexor() const noexcept;
};

/// A parsed DBC file.
struct DbcDatabase {
  std::string source;  ///< name given to the parser (file path)
  std::string version;
  std::vector<std::string> nodes;                                           ///< BU_
  std::vector<DbcMessage> messages;                                         ///< in file order
  std::map<std::string, std::map<std::int64_t, std::string>> value_tables;  ///< VAL_TABLE_
  std::string comment;                                                      ///< CM_ "..." (database comment)
  std::uint64_t skipped_statements = 0;   ///< statements of kinds not modelled (BA_, NS_, ...)
  std::uint64_t dangling_references = 0;  ///< VAL_ / CM_ / SIG_VALTYPE_ naming an unknown message or signal

  /// The message with `id` (extended or not), or nullptr.
  [[nodiscard]] const DbcMessage* find_message(std::uint32_t id, bool extended) const noexcept;
  /// The message called `name`, or nullptr.
  [[nodiscard]] const DbcMessage* find_message(std::string_view message_name) const noexcept;
  /// Total number of signals over all messages.
  [[nodiscard]] std::size_t signal_count() const noexcept;

  /// Rebuilds the id / name indexes; `parse_dbc` calls it, call it after editing `messages`.
  void reindex();

 private:
  std::unordered_map<std::uint64_t, std::size_t> by_id_;
  std::unordered_map<std::string, std::size_t> by_name_;
};

/// Parses a DBC from `input`; `source_name` names it in errors. Throws
/// DbcError "<source>:<line>: <what>" on a malformed BO_, SG_, VAL_,
/// VAL_TABLE_, CM_ or SIG_VALTYPE_ statement, a line that starts with no DBC
/// keyword (upper case, digits, '_'), an SG_ outside any message, a
/// duplicate message id, or a signal whose bits do not fit its length rules.
/// A VAL_ / CM_ / SIG_VALTYPE_ naming an unknown message or signal is not an
/// error (real files have them): it is counted in `dangling_references`.
[[nodiscard]] DbcDatabase parse_dbc(std::istream& input, std::string_view source_name);

}  // namespace cooptraj::can
