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

  text = fileread (file);
  lines = regexp (text, '\r?\n', 'split');
  if (~isempty (lines) && isempty (lines{end}))
    lines(end) = [];
  end
  comments = {};
  first = 1;
  while (first <= numel (lines) && strncmp (lines{first}, '#', 1))
    comments{end+1} = lines{first};
    first = first + 1;
  end
  if (first > numel (lines))
    error ('riasmc_load_run: %s has no header line', file);
  end
  columns = strsplit (lines{first}, ',');
  body = lines(first+1:end);
  ncol = numel (columns);
  fields = cell (numel (body), ncol);
  keep = true (numel (body), 1);
  for i = 1:numel (body)
    f = strsplit (body{i}, ',');
    if (numel (f) ~= ncol)
      keep(i) = false;   % an incomplete last line of a run that did not finish
      continue;
    end
    fields(i, :) = f;
  end
  fields = fields(keep, :);

  run.columns = columns;
  run.data = struct ();
  for c = 1:ncol
    name = columns{c};
    if (strcmp (name, 'flags'))
      run.data.(name) = fields(:, c);
    else
      run.data.(name) = str2double (fields(:, c));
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
