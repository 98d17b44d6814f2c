#pragma once
// The one option parser of the Qt programs (riasmc-tuner's commands and its GUI start-up),
// on QCommandLineParser, with the conventions of every command (the README's "The command line"):
//   - long options only: "--name VALUE" or "--name=VALUE" (the next argument is the value
//     even when it starts with '-', so "--bias -0.1" works);
//   - an option with a value is given once, a repeatable one keeps every value in order;
//   - a flag takes no value;
//   - everything else is an argument (positional()); after "--" every argument is one.
// Errors are refusals (ConfigError, app/config_error.h) naming the command and the option and
// saying what is wrong; the caller exits 2:
//   "identify: unknown option '--frob' (see --help)", "run: --csv needs a value",
//   "compare: --plot is given twice", "identify: --rls takes no value".
//
// Threading: GUI / CLI thread (plain object).

#include <QCommandLineParser>
#include <QString>
#include <QStringList>

namespace riasmc::app {

class CommandOptions
{
public:
    /// command names the errors ("run", "identify", ...). Option names are given with or
    /// without their leading "--".
    explicit CommandOptions(const QString &command);
    CommandOptions(const QString &command, const QStringList &single, const QStringList &repeatable,
                   const QStringList &flags);

    /// "--name VALUE", at most once.
    CommandOptions &single(const QString &name);
    /// "--name VALUE", repeatable.
    CommandOptions &repeatable(const QString &name);
    /// "--name", no value.
    CommandOptions &flag(const QString &name);

    /// Parses args (without the command). @throws ConfigError with the message above.
    void parse(const QStringList &args);

    bool isSet(const QString &name) const;
    /// The value of a single option (the last of a repeatable one), else fallback.
    QString value(const QString &name, const QString &fallback = QString()) const;
    QStringList values(const QString &name) const;
    QStringList positional() const;

private:
    QString m_command;
    QCommandLineParser m_parser;
    QStringList m_single, m_repeatable, m_flags;
};

} // namespace riasmc::app
