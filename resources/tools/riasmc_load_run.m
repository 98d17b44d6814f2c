function run = riasmc_load_run (file)
  % RIASMC_LOAD_RUN  Load a RIASMC Tuner run (NAME.csv, NAME.meta.json, NAME.events.csv).
  %
  %   run = riasmc_load_run ('runs/demo.csv');
  %   plot (run.data.t, run.data.y, run.data.t, run.data.y_ref);
  %   xlabel (['t [' run.units.t ']']);  ylabel (['y [' run.units.y ']']);
  %
  % Returns a struct with
  %   data     one field per CSV column, a column vector each (flags: a cell array of text)
  %   columns  the column names in file order (cell array)
  %   units    one field per column, its unit ('' when dimensionless or not known)
  %   meta     the sidecar NAME.meta.json (version, preset, parameters, device, ...), or
  %            a struct with a field "comments" (the '#' lines) for the --csv-comments layout
  %   events   struct with fields t, k (vectors) and kind, key, old, new, message (cells)
  %
  % Works in GNU Octave (7 or later: jsondecode) and MATLAB (R2016b or later).
  % See docs/csv-format.md for the columns.

  % The numbers with dlmread (exact: textscan's %f is off in the last digit of values such
  % as 0.005; empty and text fields become NaN), the flags text with textscan (every other
  % field skipped). Empty fields are kept (strsplit collapsed ",," and dropped every row
  % whose flags were empty); a last line without its newline is a record a run did not
  % finish, and is left out.
  text = fileread (file);
  if (any (text(1:min (end, 65536)) == 13))   % CRLF files
    text = strrep (text, char ([13 10]), char (10));
  end
  % The first newline at or after i (lines are at most 1 MiB: no copy of the whole text).
  next_newline = @(i) i - 1 + find (text(i:min (end, i + 2^20)) == 10, 1);
  comments = {};
  pos = 1;
  while (pos <= numel (text) && text(pos) == '#')
    nl = next_newline (pos);
    if (isempty (nl))
      nl = numel (text) + 1;
    end
    comments{end+1} = text(pos:nl-1);
    pos = nl + 1;
  end
  nl = [];
  if (pos <= numel (text))
    nl = next_newline (pos);
  end
  if (isempty (nl))
    error ('riasmc_load_run: %s has no header line', file);
  end
  columns = regexp (text(pos:nl-1), ',', 'split');
  ncol = numel (columns);
  body = text(nl+1:end);
  if (~isempty (body) && body(end) ~= 10)
    last = find (body(max (1, end - 2^20):end) == 10, 1, 'last');
    if (isempty (last))
      body = '';
    else
      body = body(1:max (1, numel (body) - 2^20) - 1 + last);
    end
  end
  textual = strcmp (columns, 'flags');
  if (isempty (body))
    numbers = zeros (0, ncol);
    flags = cell (0, 1);
  else
    formats = repmat ({'%*s'}, 1, ncol);
    formats(textual) = {'%s'};
    if (~any (textual))
      formats{1} = '%s';
    end
    scanned = textscan (body, [formats{:}], 'Delimiter', ',', 'EndOfLine', '\n', ...
                        'Whitespace', '', 'ReturnOnError', false);
    flags = scanned{1};
    numbers = dlmread (file, ',', numel (comments) + 1, 0, 'emptyvalue', NaN);
    rows = numel (flags);
    if (size (numbers, 1) < rows)
      error ('riasmc_load_run: %s: %d records, %d read as numbers', file, rows, size (numbers, 1));
    end
    numbers = [numbers(1:rows, :), NaN(rows, max (0, ncol - size (numbers, 2)))];
  end

  run.columns = columns;
  run.data = struct ();
  for c = 1:ncol
    if (textual(c))
      run.data.(columns{c}) = flags;
    else
      run.data.(columns{c}) = numbers(:, c);
    end
  end

  meta = struct ('comments', {comments});
  base = regexprep (regexprep (file, '\.part$', ''), '\.csv$', '');
  for candidate = {[base '.meta.json'], [base '.meta.json.part']}
    if (exist (candidate{1}, 'file'))
      meta = jsondecode (fileread (candidate{1}));
      break;
    end
  end
  run.meta = meta;
  run.units = struct ();
  for c = 1:ncol
    unit = '';
    if (isfield (meta, 'units') && isfield (meta.units, columns{c}))
      unit = meta.units.(columns{c});
    end
    run.units.(columns{c}) = unit;
  end

  run.events = struct ('t', zeros (0, 1), 'k', zeros (0, 1), 'kind', {{}}, 'key', {{}}, ...
                       'old', {{}}, 'new', {{}}, 'message', {{}});
  events = [base '.events.csv'];
  if (~exist (events, 'file') && exist ([events '.part'], 'file'))
    events = [events '.part'];
  end
  if (exist (events, 'file'))
    elines = regexp (fileread (events), '\r?\n', 'split');
    names = {'t', 'k', 'kind', 'key', 'old', 'new', 'message'};
    for i = 2:numel (elines)
      if (isempty (elines{i}))
        continue;
      end
      % A field is "quoted, with "" for a quote" or anything up to the next comma.
      tok = regexp ([elines{i} ','], '("(?:[^"]|"")*"|[^,]*),', 'tokens');
      tok = cellfun (@(x) x{1}, tok, 'UniformOutput', false);
      if (numel (tok) < numel (names))
        continue;
      end
      for j = 1:numel (names)
        v = tok{j};
        if (numel (v) >= 2 && v(1) == '"')
          v = strrep (v(2:end-1), '""', '"');
        end
        if (j <= 2)
          run.events.(names{j})(end+1, 1) = str2double (v);
        else
          run.events.(names{j}){end+1, 1} = v;
        end
      end
    end
  end
end
