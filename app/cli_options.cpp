#include "app/cli_options.h"

#include "app/config_error.h"
#include "app/file_names.h"

namespace riasmc::app {

namespace {

std::vector<std::string> bytes(const QStringList &list)
{
    std::vector<std::string> v;
    v.reserve(static_cast<std::size_t>(list.size()));
    for (const QString &s : list)
        v.push_back(argumentBytes(s).toStdString());
    return v;
}

QStringList strings(const std::vector<std::string> &list)
{
    QStringList v;
    for (const std::string &s : list)
        v << argumentString(QByteArray::fromStdString(s));
    return v;
}

} // namespace

CommandOptions::CommandOptions(const QString &command)
    : m_command(command), m_set(command.toStdString())
{
}

CommandOptions::CommandOptions(const QString &command, const QStringList &single,
                               const QStringList &repeatable, const QStringList &flags)
    : CommandOptions(command)
{
    for (const QString &n : single)
        this->single(n);
    for (const QString &n : repeatable)
        this->repeatable(n);
    for (const QString &n : flags)
        flag(n);
}

CommandOptions &CommandOptions::single(const QString &option)
{
    m_set.single(option.toStdString());
    return *this;
}

CommandOptions &CommandOptions::repeatable(const QString &option)
{
    m_set.repeatable(option.toStdString());
    return *this;
}

CommandOptions &CommandOptions::flag(const QString &option)
{
    m_set.flag(option.toStdString());
    return *this;
}

void CommandOptions::parse(const QStringList &args)
{
    const std::string error = m_set.parse(bytes(args));
    if (!error.empty())
        throw ConfigError{argumentString(QByteArray::fromStdString(error))};
}

bool CommandOptions::isSet(const QString &name) const
{
    return m_set.isSet(name.toStdString());
}

QString CommandOptions::value(const QString &name, const QString &fallback) const
{
    const std::vector<std::string> v = m_set.values(name.toStdString());
    return v.empty() ? fallback : argumentString(QByteArray::fromStdString(v.back()));
}

QStringList CommandOptions::values(const QString &name) const
{
    return strings(m_set.values(name.toStdString()));
}

QStringList CommandOptions::positional() const
{
    return strings(m_set.positional());
}

} // namespace riasmc::app
