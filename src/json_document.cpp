// One-line errors for user JSON (see json_document.h).
#include "src/json_document.h"

#include <algorithm>

#include "src/log.h"

namespace kdswap {
namespace {

// e.what() is "[json.exception.KIND.ID] message": the message alone, on one line.
std::string messageOf(const nlohmann::json::exception& e) {
    std::string msg = e.what();
    const std::size_t close = msg.find("] ");
    if (close != std::string::npos) msg = msg.substr(close + 2);
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    return msg;
}

}  // namespace

nlohmann::json parseJsonDocument(const std::string& text, const std::string& what) {
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        throw Error(fmt(what, ": malformed JSON: ", messageOf(e)));
    } catch (const nlohmann::json::out_of_range& e) {
        throw Error(fmt(what, ": malformed JSON: ", messageOf(e), "; expected a finite number"));
    } catch (const nlohmann::json::exception& e) {
        throw Error(fmt(what, ": malformed JSON: ", messageOf(e)));
    }
}

}  // namespace kdswap
