export { AccountMenu } from "./components/account-menu";
export { RequireAuth, safeNext } from "./components/require-auth";
export { SignInForm } from "./components/sign-in-form";
export { useCachedMe, useMe, type Me } from "./api/auth";
export { AuthenticatorSetup } from "./components/authenticator-setup";
