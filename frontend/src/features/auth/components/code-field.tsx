import type { ReactNode, Ref } from "react";

/** What a six-digit authenticator code may look like as typed (spaces allowed between the digits). */
export const CODE_PATTERN = "\\s*(\\d\\s*){6}";

/** A labelled field for a 6-digit authenticator code (numeric keyboard, the browser's one-time-code fill). */
export function CodeField({
  id,
  label,
  hint,
  value,
  onChange,
  required = false,
  invalid = false,
  inputRef,
}: {
  id: string;
  label: string;
  hint: ReactNode;
  value: string;
  onChange: (value: string) => void;
  required?: boolean;
  invalid?: boolean;
  inputRef?: Ref<HTMLInputElement>;
}) {
  return (
    <div className="field">
      <label htmlFor={id}>{label}</label>
      <p id={`${id}-hint`} className="muted">
        {hint}
      </p>
      <input
        id={id}
        type="text"
        inputMode="numeric"
        autoComplete="one-time-code"
        pattern={CODE_PATTERN}
        maxLength={10}
        required={required}
        ref={inputRef}
        aria-describedby={`${id}-hint`}
        aria-invalid={invalid || undefined}
        value={value}
        onChange={(e) => onChange(e.target.value)}
      />
    </div>
  );
}
