#include "devices/device.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace riasmc::dev {

DeviceStats DeviceCounters::snapshot() const
{
    DeviceStats s;
    s.framesSent = value(framesSent);
    s.framesReceived = value(framesReceived);
    s.lostFrames = value(lostFrames);
    s.lateFrames = value(lateFrames);
    s.errorFrames = value(errorFrames);
    s.deviceErrors = value(deviceErrors);
    s.staleCycles = value(staleCycles);
    s.skippedSamples = value(skippedSamples);
    s.clockRatio = clockRatio.load(std::memory_order_relaxed);
    return s;
}

void DeviceCounters::reset()
{
    for (std::atomic<std::uint64_t> *c :
         {&framesSent, &framesReceived, &lostFrames, &lateFrames, &errorFrames, &deviceErrors,
          &staleCycles, &skippedSamples})
        c->store(0, std::memory_order_relaxed);
    clockRatio.store(0.0, std::memory_order_relaxed);
}

const char *toString(DeviceState state)
{
    switch (state) {
    case DeviceState::Unconfigured:
        return "unconfigured";
    case DeviceState::Inactive:
        return "inactive";
    case DeviceState::Active:
        return "active";
    case DeviceState::Error:
        return "error";
    }
    return "?";
}

std::string printableText(const char *text, std::size_t length, std::size_t maxBytes)
{
    std::string out;
    const auto *p = reinterpret_cast<const unsigned char *>(text);
    const std::size_t n = length < maxBytes ? length : maxBytes;
    auto escape = [&out](unsigned char c) {
        static const char hex[] = "0123456789abcdef";
        out += "\\x";
        out += hex[c >> 4];
        out += hex[c & 15];
    };
    std::size_t i = 0;
    while (i < n) {
        const unsigned char c = p[i];
        if (c < 0x80) {
            if (c < 0x20 || c == 0x7f)
                escape(c);
            else
                out += static_cast<char>(c);
            ++i;
            continue;
        }
        // A UTF-8 sequence: its length from the lead byte, continuation bytes 10xxxxxx,
        // no overlong forms, no surrogates, at most U+10FFFF.
        int len = 0;
        std::uint32_t cp = 0;
        if (c >= 0xc2 && c <= 0xdf) {
            len = 2;
            cp = c & 0x1f;
        } else if (c >= 0xe0 && c <= 0xef) {
            len = 3;
            cp = c & 0x0f;
        } else if (c >= 0xf0 && c <= 0xf4) {
            len = 4;
            cp = c & 0x07;
        }
        bool ok = len > 0 && i + static_cast<std::size_t>(len) <= n;
        for (int j = 1; ok && j < len; ++j) {
            const unsigned char cc = p[i + static_cast<std::size_t>(j)];
            ok = (cc & 0xc0) == 0x80;
            cp = (cp << 6) | (cc & 0x3f);
        }
        ok = ok && !(len == 3 && cp < 0x800) && !(len == 4 && (cp < 0x10000 || cp > 0x10ffff)) &&
             !(cp >= 0xd800 && cp <= 0xdfff) && !(cp >= 0x80 && cp <= 0x9f);
        if (!ok) {
            escape(c);
            ++i;
            continue;
        }
        out.append(text + i, static_cast<std::size_t>(len));
        i += static_cast<std::size_t>(len);
    }
    if (length > maxBytes)
        out += "...";
    return out;
}

std::string toText(const SettingValue &value)
{
    struct Visitor
    {
        std::string operator()(bool b) const { return b ? "true" : "false"; }
        std::string operator()(long long i) const { return std::to_string(i); }
        std::string operator()(double d) const
        {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.17g", d);
            return buf;
        }
        std::string operator()(const std::string &s) const { return "\"" + s + "\""; }
    };
    return std::visit(Visitor{}, value);
}

Result Device::configure(const Settings &settings)
{
    return configureWith(settings, nullptr);
}

Result Device::configure(const Settings &settings, const PlantConfig &plant)
{
    return configureWith(settings, &plant);
}

Result Device::doConfigurePlant(const Settings &, const PlantConfig &)
{
    return Result::failure("configure() refused: the '" + info().name +
                           "' backend simulates no plant");
}

Result Device::configureWith(const Settings &settings, const PlantConfig *plant)
{
    if (plant && !info().simulatesPlant)
        return Result::failure("configure() refused: the '" + info().name +
                               "' backend simulates no plant");
    const DeviceState s = state();
    if (s == DeviceState::Active)
        return Result::failure("configure() refused: the device is active; deactivate it first");
    if (s != DeviceState::Unconfigured)
        cleanup();
    Settings full;
    if (Result v = validateSettings(info(), settings, &full); !v)
        return v;
    Result r = plant ? doConfigurePlant(full, *plant) : doConfigure(full);
    if (!r) {
        setError(r.message);
        doCleanup();
        m_state.store(DeviceState::Unconfigured, std::memory_order_release);
        return r;
    }
    m_state.store(DeviceState::Inactive, std::memory_order_release);
    return r;
}

Result Device::activate()
{
    const DeviceState s = state();
    if (s == DeviceState::Active)
        return Result::success();
    if (s != DeviceState::Inactive)
        return Result::failure(std::string("activate() refused: the device is ") + toString(s) +
                               ", it must be configured (inactive) first");
    Result r = doActivate();
    if (!r) {
        setError(r.message);
        return r;
    }
    m_state.store(DeviceState::Active, std::memory_order_release);
    return r;
}

Result Device::deactivate()
{
    const DeviceState s = state();
    if (s == DeviceState::Unconfigured || s == DeviceState::Inactive)
        return Result::success();
    // Safe output first, whatever state we are in, then let the backend quiet the link.
    doSafeOutput();
    Result r = doDeactivate();
    m_state.store(DeviceState::Inactive, std::memory_order_release);
    if (!r)
        setError(r.message);
    return r;
}

void Device::cleanup()
{
    if (state() == DeviceState::Active || state() == DeviceState::Error)
        deactivate();
    if (state() != DeviceState::Unconfigured)
        doCleanup();
    m_state.store(DeviceState::Unconfigured, std::memory_order_release);
}

IoStatus Device::read(double t, Measurement &out)
{
    const DeviceState s = state();
    if (s != DeviceState::Active && s != DeviceState::Inactive)
        return s == DeviceState::Error ? IoStatus::Error : IoStatus::Refused;
    const IoStatus st = doRead(t, out);
    if (st == IoStatus::Error) {
        m_state.store(DeviceState::Error, std::memory_order_release);
        doSafeOutput();
    }
    return st;
}

IoStatus Device::write(double t, double u)
{
    const DeviceState s = state();
    if (s == DeviceState::Error)
        return IoStatus::Error;
    if (s != DeviceState::Active)
        return IoStatus::Refused;
    const IoStatus st = doWrite(t, u);
    if (st == IoStatus::Error) {
        m_state.store(DeviceState::Error, std::memory_order_release);
        doSafeOutput();
    }
    return st;
}

std::string Device::lastError() const
{
    char copy[kMaxErrorText + 1];
    {
        std::lock_guard<std::mutex> lock(m_errorMutex);
        std::memcpy(copy, m_lastError, sizeof copy);
    }
    return copy;
}

namespace {

/// printableText() into a fixed buffer, without allocating: control characters become '?'
/// (the full \xHH escaping needs room to grow; this is for the real-time paths).
void copyPrintable(char *dst, std::size_t capacity, const char *src)
{
    std::size_t n = 0;
    for (; src && src[n] && n + 1 < capacity; ++n) {
        const auto c = static_cast<unsigned char>(src[n]);
        dst[n] = (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
    }
    dst[n] = '\0';
}

} // namespace

void Device::setError(const char *message)
{
    std::lock_guard<std::mutex> lock(m_errorMutex);
    copyPrintable(m_lastError, sizeof m_lastError, message);
}

void Device::postNotice(const char *text)
{
    Notice n;
    copyPrintable(n.text, sizeof n.text, text);
    m_notices.tryPush(n);
}

namespace {

std::string describeValid(const SettingSpec &spec)
{
    std::ostringstream os;
    switch (spec.type) {
    case SettingSpec::Type::Bool:
        os << "true or false";
        break;
    case SettingSpec::Type::Int:
        os << "an integer";
        if (spec.hasRange)
            os << " in " << static_cast<long long>(spec.min) << ".."
               << static_cast<long long>(spec.max);
        break;
    case SettingSpec::Type::Double:
        os << "a number";
        if (spec.hasRange)
            os << " in [" << spec.min << ", " << spec.max << "]";
        break;
    case SettingSpec::Type::String:
        os << "a string";
        break;
    case SettingSpec::Type::Choice: {
        os << "one of ";
        for (size_t i = 0; i < spec.choices.size(); ++i)
            os << (i ? ", " : "") << '"' << spec.choices[i] << '"';
        break;
    }
    }
    return os.str();
}

/// A value as a message shows it: printable, at most 80 bytes of it.
std::string shownValue(const SettingValue &value)
{
    return printableText(toText(value), 80);
}

} // namespace

Result Device::validateSettings(const DeviceInfo &info, const Settings &in, Settings *out)
{
    Settings full;
    for (const SettingSpec &spec : info.settings)
        full[spec.key] = spec.defaultValue;
    for (const auto &[key, value] : in) {
        const SettingSpec *spec = nullptr;
        for (const SettingSpec &candidate : info.settings)
            if (candidate.key == key)
                spec = &candidate;
        if (!spec) {
            std::string known;
            for (const SettingSpec &candidate : info.settings)
                known += (known.empty() ? "" : ", ") + candidate.key;
            return Result::failure("device." + printableText(key, 80) +
                                   ": unknown setting of the '" + info.name +
                                   "' backend (known: " + (known.empty() ? "none" : known) + ")");
        }
        const std::string bad = "device." + key + " = " + shownValue(value) +
                                " is invalid: expected " + describeValid(*spec);
        SettingValue v = value;
        switch (spec->type) {
        case SettingSpec::Type::Bool:
            if (!std::holds_alternative<bool>(v))
                return Result::failure(bad);
            break;
        case SettingSpec::Type::Int: {
            if (std::holds_alternative<double>(v)) {
                const double d = std::get<double>(v);
                if (std::floor(d) != d || !std::isfinite(d))
                    return Result::failure(bad);
                v = static_cast<long long>(d);
            }
            if (!std::holds_alternative<long long>(v))
                return Result::failure(bad);
            const auto i = std::get<long long>(v);
            if (spec->hasRange && (i < spec->min || i > spec->max))
                return Result::failure(bad);
            break;
        }
        case SettingSpec::Type::Double: {
            if (std::holds_alternative<long long>(v))
                v = static_cast<double>(std::get<long long>(v));
            if (!std::holds_alternative<double>(v))
                return Result::failure(bad);
            const double d = std::get<double>(v);
            if (!std::isfinite(d) || (spec->hasRange && (d < spec->min || d > spec->max)))
                return Result::failure(bad);
            break;
        }
        case SettingSpec::Type::String:
            if (!std::holds_alternative<std::string>(v))
                return Result::failure(bad);
            break;
        case SettingSpec::Type::Choice: {
            if (!std::holds_alternative<std::string>(v))
                return Result::failure(bad);
            bool found = false;
            for (const std::string &c : spec->choices)
                found = found || c == std::get<std::string>(v);
            if (!found)
                return Result::failure(bad);
            break;
        }
        }
        if (spec->check) {
            const std::string why = spec->check(v);
            if (!why.empty()) {
                return Result::failure("device." + key + " = " + shownValue(value) +
                                       " is invalid: " + why);
            }
        }
        full[key] = v;
    }
    if (info.checkCombination) {
        if (const std::string why = info.checkCombination(full); !why.empty())
            return Result::failure(why);
    }
    if (out)
        *out = std::move(full);
    return Result::success();
}

} // namespace riasmc::dev
