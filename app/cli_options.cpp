#include "app/cli_options.h"

#include "app/config_error.h"

namespace riasmc::app {

namespace {

/// A long option "--name" or "--name=value": its name, else empty.
QString optionName(const QString &arg)
{
    if (!arg.startsWith(QLatin1String("--")) || arg == QLatin1String("--"))
        return {};
    const int eq = arg.indexOf(QLatin1Char('='));
    return (eq > 0 ? arg.left(eq) : arg).mid(2);
}

/// "--name" or "name": name.
QString bare(const QString &name)
{
    return name.startsWith(QLatin1String("--")) ? name.mid(2) : name;
}

} // namespace

CommandOptions::CommandOptions(const QString &command) : m_command(command)
{
    m_parser.setSingleDashWordOptionMode(QCommandLineParser::ParseAsLongOptions);
    m_parser.setOptionsAfterPositionalArgumentsMode(QCommandLineParser::ParseAsOptions);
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
    const QString name = bare(option);
    m_parser.addOption(QCommandLineOption(name, QString(), QStringLiteral("value")));
    m_single << name;
    return *this;
}

CommandOptions &CommandOptions::repeatable(const QString &option)
{
    const QString name = bare(option);
    m_parser.addOption(QCommandLineOption(name, QString(), QStringLiteral("value")));
    m_repeatable << name;
    return *this;
}

CommandOptions &CommandOptions::flag(const QString &option)
{
    const QString name = bare(option);
    m_parser.addOption(QCommandLineOption(name));
    m_flags << name;
    return *this;
}

void CommandOptions::parse(const QStringList &args)
{
    const QString prefix = m_command + QStringLiteral(": ");
    if (!m_parser.parse(QStringList{m_command} + args)) {
        // Say it in the commands' words: which option, and what is wrong with it.
        for (int i = 0; i < args.size(); ++i) {
            if (args[i] == QLatin1String("--"))
                break;
            const QString name = optionName(args[i]);
            const bool known =
                m_single.contains(name) || m_repeatable.contains(name) || m_flags.contains(name);
            if (args[i].startsWith(QLatin1Char('-')) && args[i] != QLatin1String("-") && !known)
                throw ConfigError{prefix + QStringLiteral("unknown option '") + args[i] +
                                  QStringLiteral("' (see --help)")};
            if (!known)
                continue;
            const bool assigned = args[i].contains(QLatin1Char('='));
            if (m_flags.contains(name) && assigned)
                throw ConfigError{prefix + QStringLiteral("--") + name +
                                  QStringLiteral(" takes no value")};
            if (!m_flags.contains(name) && !assigned && ++i >= args.size())
                throw ConfigError{prefix + QStringLiteral("--") + name +
                                  QStringLiteral(" needs a value")};
        }
        throw ConfigError{prefix + m_parser.errorText() + QStringLiteral(" (see --help)")};
    }
    for (const QString &name : m_single)
        if (m_parser.values(name).size() > 1)
            throw ConfigError{prefix + QStringLiteral("--") + name +
                              QStringLiteral(" is given twice")};
}

bool CommandOptions::isSet(const QString &name) const
{
    return m_parser.isSet(bare(name));
}

QString CommandOptions::value(const QString &name, const QString &fallback) const
{
    const QStringList v = m_parser.values(bare(name));
    return v.isEmpty() ? fallback : v.last();
}

QStringList CommandOptions::values(const QString &name) const
{
    return m_parser.values(bare(name));
}

QStringList CommandOptions::positional() const
{
    return m_parser.positionalArguments();
}

} // namespace riasmc::app
