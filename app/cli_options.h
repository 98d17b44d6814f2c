#pragma once
// The option parser of riasmc-tuner's commands and its GUI start-up: the one parser of every
// program (core/option_set.h, which says the conventions: "--name VALUE" or "--name=VALUE",
// no empty values, single, repeatable and flag options, --help/-h and --version known to
// every command, "--" ends the options) with QString values. Arguments are passed as the
// program received them (app/file_names.h: bytes that are not UTF-8 survive).
// Errors are refusals (ConfigError, app/config_error.h) naming the command and the option and
// saying what is wrong; the caller exits 2:
//   "identify: unknown option '--frob' (see --help)", "run: --csv needs a value",
//   "run: --csv has an empty value: give a value or leave the option out",
//   "compare: --plot is given twice", "identify: --rls takes no value".
//
// Threading: GUI / CLI thread (plain object).

#include "core/option_set.h"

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
    /// --help or -h was given / --version was given (the command prints and exits 0).
    bool helpAsked() const { return m_set.helpAsked(); }
    bool versionAsked() const { return m_set.versionAsked(); }

private:
    QString m_command;
    cli::OptionSet m_set;
};

} // namespace riasmc::app
